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

// A covered centre (px, py) of `pixel`: the depth plane there, relative to vertex v0, and
// the hit recorded.
void record_pixel(ivec2 pixel, int px, int py, ivec2 v0, vec3 plane, uint triangle) {
    vec2 rel = vec2(float(int64_t(px) - int64_t(v0.x)), float(int64_t(py) - int64_t(v0.y)));
    precise float depth = max((plane.z + plane.x * rel.x) + plane.y * rel.y, 0.0);
    record_hit(uint(pixel.y) * view.extent.x + uint(pixel.x), depth, triangle);
    mark_segments(uint(pixel.y), uint(pixel.x), uint(pixel.x));
}

// The next tile of a job, row by row through the primitive's tile rectangle.
void next_tile(inout ivec2 t, inout uint i, int rect_first_x, int rect_last_x) {
    i++;
    t.x++;
    if (t.x > rect_last_x) {
        t = ivec2(rect_first_x, t.y + 1);
    }
}

// The largest value edge function e = A px + B py + C takes at the pixel centres of tile
// t (fixed point): at the corner centre its coefficients' signs point to.
int64_t tile_edge_max(ivec2 t, int A, int B, int64_t C) {
    const int one = int(1u << SUBPIXEL_BITS);
    ivec2 lo = t * int(TILE_SIZE) * one + one / 2;
    ivec2 hi = lo + int(TILE_SIZE - 1u) * one;
    int px = A > 0 ? hi.x : lo.x;
    int py = B > 0 ? hi.y : lo.y;
    return int64_t(A) * int64_t(px) + int64_t(B) * int64_t(py) + C;
}

// Whether the triangle covers no pixel centre of tile t: one of its edges is negative at
// every centre of the tile (a centre on an edge, e = 0, may be inside: not missed).
bool tile_missed(ivec2 t, ivec3 A, ivec3 B, i64vec3 C) {
    return tile_edge_max(t, A.x, B.x, C.x) < 0 || tile_edge_max(t, A.y, B.y, C.y) < 0 ||
           tile_edge_max(t, A.z, B.z, C.z) < 0;
}

// The same for a polygon of up to MAX_POLY_VERTS edges (the padding edges, A = B = 0 and
// C = 1, never miss).
bool polygon_tile_missed(ivec2 t, int A[MAX_POLY_VERTS], int B[MAX_POLY_VERTS], int64_t C[MAX_POLY_VERTS]) {
    bool missed = false;
    for (uint k = 0u; k < MAX_POLY_VERTS; k++) {
        missed = missed || tile_edge_max(t, A[k], B[k], C[k]) < 0;
    }
    return missed;
}

void main() {
    // Dispatched indirectly for the queued jobs (rows of DISPATCH_ROW), only when they
    // fit; no early return keeps the loads below uniform.
    // The last row may run past the jobs: those workgroups walk no tile.
    uint raw = gl_WorkGroupID.y * DISPATCH_ROW + gl_WorkGroupID.x;
    uint job = min(raw, job_count - 1u);
    Job jb = jobs[job];
    Prim prim = prims[jb.prim];
    ivec2 rect_first = prim.tile_first;
    ivec2 rect_last = prim.tile_last;
    uint width = uint(rect_last.x - rect_first.x + 1);
    uint tiles = width * uint(rect_last.y - rect_first.y + 1);
    uint first = jb.first_tile;
    uint last = raw < job_count ? min(first + JOB_TILES, tiles) : first;
    ivec2 tile = ivec2(rect_first.x + int(first % width), rect_first.y + int(first / width));

    // The edge functions e = A px + B py + C of the polygon's edges (a -> b: A = -dy,
    // B = dx, C = dy a.x - dx a.y), exact in 64 bits within the guard band (|C| < 2^59, far inside int64),
    // set up once per workgroup: inside the tile loop nothing is loaded from memory.
    uint n = prim.count;
    int A[MAX_POLY_VERTS];
    int B[MAX_POLY_VERTS];
    int64_t C[MAX_POLY_VERTS];
    bool top_left[MAX_POLY_VERTS];
    for (uint k = 0u; k < MAX_POLY_VERTS; k++) {
        ivec2 a = prim.v[k];
        ivec2 b = prim.v[k + 1u == n ? 0u : min(k + 1u, MAX_POLY_VERTS - 1u)];
        // |dx|, |dy| < 2^30 within the guard band: A and B fit 32 bits, their products
        // with a pixel centre (< 2^22) are widening 32 x 32 -> 64-bit multiplies.
        int dx = b.x - a.x;
        int dy = b.y - a.y;
        // Edges past the polygon's own are always inside.
        A[k] = k < n ? -dy : 0;
        B[k] = k < n ? dx : 0;
        C[k] = k < n ? int64_t(dy) * int64_t(a.x) - int64_t(dx) * int64_t(a.y) : int64_t(1);
        top_left[k] = (dy == 0 && dx > 0) || dy < 0;
    }
    ivec2 v0 = prim.v[0];
    vec3 plane = vec3(prim.depth_slope, prim.depth_origin);
    uint triangle = prim.triangle;

    const int one = int(1u << SUBPIXEL_BITS);
    // Triangles (most primitives) test three edges; polygons left by clipping all eight
    // slots (the padding is always inside). Each loop's condition holds the case, so the
    // loop of the other case stops after one masked pass (llvmpipe predicates control
    // flow and leaves a loop only at its back edge, once no lane is active).
    // Tiles of the rectangle that lie wholly outside an edge are skipped before any pixel
    // work (tile_missed): the test is the same for every invocation, so the skipping loop
    // runs only its own few instructions, where a pixel's test and hit would run masked.
    ivec3 tA = ivec3(A[0], A[1], A[2]);
    ivec3 tB = ivec3(B[0], B[1], B[2]);
    i64vec3 tC = i64vec3(C[0], C[1], C[2]);
    bvec3 tTL = bvec3(top_left[0], top_left[1], top_left[2]);
    ivec2 t = tile;
    uint i = first;
    for (;;) {
        while (n == 3u && i < last && tile_missed(t, tA, tB, tC)) {
            next_tile(t, i, rect_first.x, rect_last.x);
        }
        if (n != 3u || i >= last) {
            break;
        }
        ivec2 pixel = t * int(TILE_SIZE) + ivec2(gl_LocalInvocationID.xy);
        int px = pixel.x * one + one / 2;
        int py = pixel.y * one + one / 2;
        i64vec3 e = i64vec3(tA) * int64_t(px) + i64vec3(tB) * int64_t(py) + tC;
        bvec3 in3 = bvec3(e.x > 0 || (e.x == 0 && tTL.x), e.y > 0 || (e.y == 0 && tTL.y), e.z > 0 || (e.z == 0 && tTL.z));
        if (all(in3) && all(lessThan(uvec2(pixel), view.extent))) {
            record_pixel(pixel, px, py, v0, plane, triangle);
        }
        next_tile(t, i, rect_first.x, rect_last.x);
    }
    t = tile;
    i = first;
    for (;;) {
        while (n != 3u && i < last && polygon_tile_missed(t, A, B, C)) {
            next_tile(t, i, rect_first.x, rect_last.x);
        }
        if (n == 3u || i >= last) {
            break;
        }
        ivec2 pixel = t * int(TILE_SIZE) + ivec2(gl_LocalInvocationID.xy);
        int px = pixel.x * one + one / 2;
        int py = pixel.y * one + one / 2;
        bool inside = all(lessThan(uvec2(pixel), view.extent));
        for (uint k = 0u; k < MAX_POLY_VERTS; k++) {
            int64_t e = int64_t(A[k]) * int64_t(px) + int64_t(B[k]) * int64_t(py) + C[k];
            inside = inside && (e > 0 || (e == 0 && top_left[k]));
        }
        if (inside) {
            record_pixel(pixel, px, py, v0, plane, triangle);
        }
        next_tile(t, i, rect_first.x, rect_last.x);
    }
}
