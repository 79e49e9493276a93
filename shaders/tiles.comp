#version 460
// Pass 4, the tile path: one workgroup per job, one invocation per pixel of a tile. A job
// is up to JOB_TILES tiles of one primitive's tile rectangle (a large triangle, or a
// polygon left by clipping), walked one after another. Each pixel tests its centre with
// exact 64-bit edge functions and the top-left rule and records a hit with an atomic
// minimum, so the order of jobs does not matter and the result is deterministic.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE) in;

void main() {
    // Dispatched indirectly for the queued jobs (rows of DISPATCH_ROW), only when they
    // fit; no early return keeps the loads below uniform.
    // The last row may run past the jobs: those workgroups walk no tile.
    uint raw = gl_WorkGroupID.y * DISPATCH_ROW + gl_WorkGroupID.x;
    uint job = min(raw, job_count - 1u);
    uvec2 jb = jobs[job];
    Prim prim = prims[jb.x];
    ivec4 rect = prim.tile_rect;
    uint width = uint(rect.z - rect.x + 1);
    uint tiles = width * uint(rect.w - rect.y + 1);
    uint first = jb.y;
    uint last = raw < job_count ? min(first + JOB_TILES, tiles) : first;
    ivec2 tile = ivec2(rect.x + int(first % width), rect.y + int(first / width));

    const int64_t one = int64_t(1u << SUBPIXEL_BITS);
    uint n = prim.count;
    for (uint i = first; i < last; i++) {
        ivec2 pixel = tile * int(TILE_SIZE) + ivec2(gl_LocalInvocationID.xy);
        int64_t px = int64_t(pixel.x) * one + one / 2;
        int64_t py = int64_t(pixel.y) * one + one / 2;
        bool inside = all(lessThan(uvec2(pixel), view.extent));
        for (uint k = 0u; k < n; k++) {
            ivec2 a = prim.v[k];
            ivec2 b = prim.v[k + 1u == n ? 0u : k + 1u];
            int64_t dx = int64_t(b.x) - int64_t(a.x);
            int64_t dy = int64_t(b.y) - int64_t(a.y);
            int64_t e = dx * (py - int64_t(a.y)) - dy * (px - int64_t(a.x));
            bool top_left = (dy == 0 && dx > 0) || dy < 0;
            inside = inside && (e > 0 || (e == 0 && top_left));
        }
        if (inside) {
            vec3 plane = prim.depth_plane.xyz;
            vec2 rel = vec2(float(px - int64_t(prim.v[0].x)), float(py - int64_t(prim.v[0].y)));
            precise float depth = max((plane.z + plane.x * rel.x) + plane.y * rel.y, 0.0);
            record_hit(uint(pixel.y) * view.extent.x + uint(pixel.x), depth, prim.triangle);
        }
        tile.x++;
        if (tile.x > rect.z) {
            tile = ivec2(rect.x, tile.y + 1);
        }
    }
}
