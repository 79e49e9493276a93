#version 460
// The pipeline backend's fragment stage: the driver interpolates world position and
// normal (perspective-correct), then the same lighting code as the compute shading pass.
// A degenerate triangle (surface.glsl), whose interpolation is ill-conditioned, is
// shaded from its corners by the rule every backend follows.
#include "common.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "texture.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 normal;
layout(location = 2) flat in uint triangle;
layout(location = 3) flat in uint object;
layout(location = 4) flat in vec3 triangle_normal;   // zero: a degenerate triangle
layout(location = 5) in vec2 uv;
layout(location = 6) in vec4 vertex_tint;

layout(location = 0) out uvec4 out_color;
// NDC depth bits and triangle id, as in the compute visibility buffer, then the eye
// depth's bits and the packed normal, as in its surface buffer.
layout(location = 1) out uvec4 out_visibility;

void main() {
    // Texture footprints from the driver's derivatives over pixel quads, not from the
    // triangle as the compute pass computes them (docs/lighting-model.md gives the
    // tolerance this costs); taken first, while the whole quad runs.
    vec2 uv_dx = dFdx(uv);
    vec2 uv_dy = dFdy(uv);
    // Per-object back-face culling. frontFace is counter-clockwise, and the vertex stage's
    // y flip keeps what is counter-clockwise on screen counter-clockwise for Vulkan.
    if (!gl_FrontFacing && (objects[object].flags & OBJECT_CULL_BACK_FACES) != 0u) {
        discard;
    }
    // Alpha cutout, by the rule of the compute raster (texture.glsl, cut_out) at the
    // driver's interpolated coordinates. (A fragment that discards writes no depth.)
    Material m = materials[tri_material[triangle]];
    if ((scene.flags & SCENE_CUTOUT) != 0u && cut_out(m.cutout, uv, vertex_tint.a)) {
        discard;
    }
    vec3 N = triangle_normal;
    bool degen = all(equal(N, vec3(0.0)));
    vec3 p = world;
    vec3 n = normal;
    if (degen) {
        // Rare: the corners are read only here (interpolation is ill-conditioned).
        vec3 corner[3];
        vec3 corner_normal[3];
        for (uint k = 0u; k < 3u; k++) {
            vertex_world(indices[3u * triangle + k], corner[k], corner_normal[k]);
        }
        vec3 bary;   // (N, zero here, is not used for a degenerate triangle)
        vec3 origin;
        vec3 dir;
        pixel_ray(uvec2(gl_FragCoord.xy), origin, dir);
        surface_point(corner[0], corner[1], corner[2], N, origin, dir, true, p, bary);
        n = bary.x * corner_normal[0] + bary.y * corner_normal[1] + bary.z * corner_normal[2];
    }
    n = shading_normal(n, N, degen, toward_viewer(p));
    m = textured(m, uv, uv_dx, uv_dy, vertex_tint);
    vec3 c = shade_point(m, p, n, n, ALL_LIGHTS) + m.emission.rgb;
    out_color = uvec4(quantize(c), 255u);
    out_visibility = uvec4(floatBitsToUint(gl_FragCoord.z), triangle, floatBitsToUint(eye_depth(p)), pack_normal(n));
}
