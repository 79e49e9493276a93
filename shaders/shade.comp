#version 460
// Pass 5, shading: one invocation per pixel. Rebuilds the perspective-correct world
// position and normal of the visible triangle from its id (visibility-buffer shading),
// renormalizes the normal, sums the Phong terms of every light and writes the color image.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "lighting.glsl"

layout(local_size_x = SHADE_WG_X, local_size_y = SHADE_WG_Y) in;

void main() {
    uvec2 pixel = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(pixel, view.extent))) {
        return;
    }
    uint t = uint(visibility[pixel.y * view.extent.x + pixel.x]);   // the low word: triangle id
    vec3 color = scene.background.rgb;
    if (t != NO_TRIANGLE) {
        XformedVertex a = xformed[indices[3u * t]];
        XformedVertex b = xformed[indices[3u * t + 1u]];
        XformedVertex c = xformed[indices[3u * t + 2u]];
        // Perspective-correct reconstruction: intersect the pixel's camera ray with the
        // triangle's plane, then take barycentrics from sub-triangle areas around the hit.
        // Every difference is of nearby points, so tiny triangles stay precise.
        vec3 A = a.world.xyz, B = b.world.xyz, C = c.world.xyz;
        vec3 N = cross(B - A, C - A);
        vec3 dir = pixel_ray(pixel);
        float denom = dot(N, dir);
        // An edge-on triangle that still covered a pixel: its plane holds the ray, so
        // any point of it will do; the centroid keeps the result finite.
        vec3 p = denom != 0.0 ? view.eye.xyz + dir * (dot(N, A - view.eye.xyz) / denom) : (A + B + C) / 3.0;
        vec3 bary = vec3(dot(N, cross(B - p, C - p)), dot(N, cross(C - p, A - p)), dot(N, cross(A - p, B - p)));
        float sum = bary.x + bary.y + bary.z;
        bary = sum != 0.0 ? bary / sum : vec3(1.0 / 3.0);

        vec3 n = bary.x * a.normal.xyz + bary.y * b.normal.xyz + bary.z * c.normal.xyz;
        color = shade_point(materials[tri_material[t]], p, n);
    }
    imageStore(color_out, ivec2(pixel), uvec4(quantize(color), 255u));
}
