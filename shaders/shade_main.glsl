// The body of the shading pass (shade.comp, shade_subgroup.comp): one invocation per
// pixel of the segments that show a triangle (segments.comp lists them; the background
// pass stores the others). Rebuilds the perspective-correct world position and normal of the visible
// triangle from its id (visibility-buffer shading), renormalizes the normal, sums the
// Phong terms of every light and writes the color image (and, when the view asks, the
// surface and the output planes of planes.glsl).
#ifndef SHADE_MAIN_GLSL
#define SHADE_MAIN_GLSL
#include "common.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "segments.glsl"
#include "texture.glsl"

layout(local_size_x = SHADE_WG) in;

void main() {
    // Every invocation runs to the end, shading something, so that the whole subgroup
    // takes part in the light loop (SUBGROUP_LIGHTS reads each light once per subgroup):
    // past the list or the image it shades a listed pixel and throws the color away, on
    // background triangle 0.
    bool on_image;
    uvec2 pixel = listed_pixel(hit_segments, false, on_image);
    uint hit = uint(visibility[pixel.y * view.extent.x + pixel.x]);   // the low word: triangle id
    vec3 color = scene.background.rgb;
    float depth = 0.0;
    uint normal = 0u;
    vec3 albedo = vec3(0.0);
    vec2 texcoord = vec2(0.0);
    if (scene.triangle_count > 0u) {   // the same for every invocation
        uint t = hit != NO_TRIANGLE ? hit : 0u;
        // Through texel buffers: on llvmpipe a fetch is a gather, a storage-buffer read at
        // a per-pixel address a masked scalar load per lane.
        uvec3 corner = uvec3(texelFetch(index_texels, int(3u * t)).x, texelFetch(index_texels, int(3u * t + 1u)).x,
                             texelFetch(index_texels, int(3u * t + 2u)).x);
        vec3 A = texelFetch(world_texels, int(corner.x)).xyz;
        vec3 B = texelFetch(world_texels, int(corner.y)).xyz;
        vec3 C = texelFetch(world_texels, int(corner.z)).xyz;
        vec3 na = texelFetch(normal_texels, int(corner.x)).xyz;
        vec3 nb = texelFetch(normal_texels, int(corner.y)).xyz;
        vec3 nc = texelFetch(normal_texels, int(corner.z)).xyz;
        // Perspective-correct reconstruction: intersect the pixel's camera ray with the
        // triangle's plane, then take barycentrics from sub-triangle areas around the hit
        // (surface.glsl; a degenerate triangle is shaded as its longest edge). Every
        // difference is of nearby points, so tiny triangles stay precise.
        vec3 N = cross(B - A, C - A);
        bool degen = degenerate(A, B, C, N);
        vec3 p;
        vec3 bary;
        vec3 origin;
        vec3 dir;
        pixel_ray(pixel, origin, dir);
        surface_point(A, B, C, N, origin, dir, degen, p, bary);
        vec3 v = toward_viewer(p);
        vec3 n = shading_normal(bary.x * na + bary.y * nb + bary.z * nc, N, degen, v);
        uvec2 tile_xy = pixel / TILE_SIZE;
        Material m = material_at(t);
        if (scene_has(SCENE_UVS) || scene_has(SCENE_VERTEX_COLORS)) {   // the same for every invocation
            vec4 tint = bary.x * vertex_color(corner.x) + bary.y * vertex_color(corner.y) + bary.z * vertex_color(corner.z);
            vec2 uv = vec2(0.0);
            vec2 dx = vec2(0.0);
            vec2 dy = vec2(0.0);
            if (scene_has(SCENE_UVS)) {
                mat3x2 uvs = mat3x2(vertex_uv(corner.x), vertex_uv(corner.y), vertex_uv(corner.z));
                uv = uvs * bary;
                if (scene_has(SCENE_TEXTURES)) {
                    // The footprint of the pixel: where the rays through the next pixel along
                    // x and along y meet the triangle's plane (none for a degenerate triangle).
                    vec3 unused;
                    vec3 bx;
                    vec3 by;
                    pixel_ray(pixel + uvec2(1u, 0u), origin, dir);
                    surface_point(A, B, C, N, origin, dir, degen, unused, bx);
                    pixel_ray(pixel + uvec2(0u, 1u), origin, dir);
                    surface_point(A, B, C, N, origin, dir, degen, unused, by);
                    dx = degen ? vec2(0.0) : uvs * bx - uv;
                    dy = degen ? vec2(0.0) : uvs * by - uv;
                }
            }
            m = textured(m, uv, dx, dy, tint);
            texcoord = hit != NO_TRIANGLE ? uv : texcoord;
        }
        vec3 g = degen ? n : normalize(dot(N, v) < 0.0 ? -N : N);   // the face the eye sees, for shadows
        vec3 lit = shade_point(m, p, n, g, tile_xy.y * view.tiles.x + tile_xy.x) + m.emission.rgb;
        color = hit != NO_TRIANGLE ? lit : color;
        albedo = hit != NO_TRIANGLE ? m.diffuse.rgb : albedo;
        if ((view.flags & VIEW_SURFACE) != 0u && hit != NO_TRIANGLE) {   // only where stored below
            depth = eye_depth(p);
            normal = pack_normal(n);
        }
    }
    if (on_image) {
        // The background is already there (the color image was cleared to it).
        if (hit != NO_TRIANGLE) {
            imageStore(color_out, ivec2(pixel), uvec4(quantize(color), 255u));
        }
        store_outputs(pixel.y * view.extent.x + pixel.x, depth, normal, color, albedo, texcoord);
    }
}

#endif
