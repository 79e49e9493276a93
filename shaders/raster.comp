#version 460
// Pass 5, tiled raster: one workgroup per screen tile, one invocation per pixel. The
// workgroup walks only its tile's list, staging primitives in shared memory; each pixel
// tests its centre with exact 64-bit integer edge functions and a top-left fill rule, keeps
// the nearest hit (ties go to the lower triangle index) and writes the visibility image.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "common.glsl"

layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE) in;

shared ivec2 s_v[RASTER_BATCH][MAX_POLY_VERTS];
shared vec3 s_depth[RASTER_BATCH];
shared uint s_count[RASTER_BATCH];
shared uint s_triangle[RASTER_BATCH];

// Edge a -> b of a polygon wound positive inside. A centre exactly on the edge is inside
// only for a top edge (horizontal, interior below, as rows grow downward) or a left edge.
bool inside_edge(ivec2 a, ivec2 b, int64_t px, int64_t py) {
    int64_t dx = int64_t(b.x) - int64_t(a.x);
    int64_t dy = int64_t(b.y) - int64_t(a.y);
    int64_t e = dx * (py - int64_t(a.y)) - dy * (px - int64_t(a.x));
    bool top_left = (dy == 0 && dx > 0) || dy < 0;
    return e > 0 || (e == 0 && top_left);
}

void main() {
    uvec2 pixel = gl_WorkGroupID.xy * TILE_SIZE + gl_LocalInvocationID.xy;
    bool on_image = all(lessThan(pixel, view.extent));
    uint tile = gl_WorkGroupID.y * view.tiles.x + gl_WorkGroupID.x;
    if (!lists_fit()) {
        // The scatter wrote nothing: show background, so shading stays in bounds. The
        // host sees the overflow, grows the lists and renders this frame again.
        if (on_image) {
            imageStore(visibility, ivec2(pixel), uvec4(0xFFFFFFFFu, NO_TRIANGLE, 0u, 0u));
        }
        return;
    }
    uint list_begin = list_start[tile];
    uint list_count = list_len[tile];

    const int64_t one = int64_t(1u << SUBPIXEL_BITS);
    int64_t px = int64_t(pixel.x) * one + one / 2;
    int64_t py = int64_t(pixel.y) * one + one / 2;

    uint best_depth = 0xFFFFFFFFu;
    uint best_triangle = NO_TRIANGLE;
    uint coverage = 0u;
    uint lane = gl_LocalInvocationIndex;

    for (uint base = 0u; base < list_count; base += RASTER_BATCH) {
        barrier();   // the previous batch is no longer read
        if (lane < RASTER_BATCH && base + lane < list_count) {
            uint p = list_entries[list_begin + base + lane];
            uint n = prims[p].count;
            for (uint k = 0u; k < n; k++) {
                s_v[lane][k] = prims[p].v[k];
            }
            s_depth[lane] = prims[p].depth_plane.xyz;
            s_count[lane] = n;
            s_triangle[lane] = prims[p].triangle;
        }
        barrier();

        uint batch = min(RASTER_BATCH, list_count - base);
        for (uint j = 0u; j < batch; j++) {
            uint n = s_count[j];
            bool inside = true;
            for (uint k = 0u; k < n && inside; k++) {
                inside = inside_edge(s_v[j][k], s_v[j][(k + 1u) % n], px, py);
            }
            if (!inside) {
                continue;
            }
            coverage++;
            vec3 plane = s_depth[j];
            vec2 rel = vec2(float(px - int64_t(s_v[j][0].x)), float(py - int64_t(s_v[j][0].y)));
            precise float depth = max((plane.z + plane.x * rel.x) + plane.y * rel.y, 0.0);
            if (depth > 1.0) {
                continue;   // beyond the far plane
            }
            uint key = floatBitsToUint(depth);   // non-negative floats order like their bits
            uint id = s_triangle[j];
            if (key < best_depth || (key == best_depth && id < best_triangle)) {
                best_depth = key;
                best_triangle = id;
            }
        }
    }
    if (on_image) {
        imageStore(visibility, ivec2(pixel), uvec4(best_depth, best_triangle, coverage, 0u));
    }
}
