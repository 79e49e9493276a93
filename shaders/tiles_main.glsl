// The body of the tile path (tiles.comp, tiles_columns.comp), pass 4: one workgroup per
// job, one invocation per TILE_PATH_ROWS pixels of a tile's column (TILE_SIZE /
// TILE_PATH_ROWS rows apart), a number the including file defines. A job is up to
// JOB_TILES tiles of one primitive's tile rectangle (a large triangle, or a polygon left
// by clipping), walked one after another. Each pixel tests its centre with exact 64-bit
// edge functions and the top-left rule and records a hit with an atomic minimum, so the
// order of jobs does not matter and the result is deterministic.
#ifndef TILES_MAIN_GLSL
#define TILES_MAIN_GLSL
#include "raster.glsl"

layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / TILE_PATH_ROWS) in;

// Rows between the pixels of one invocation.
const int ROW_STRIDE = int(TILE_SIZE / TILE_PATH_ROWS);

// A covered centre (px, py) of `pixel`: the depth plane there, relative to vertex v0, and
// the hit recorded.
void record_pixel(ivec2 pixel, int px, int py, ivec2 v0, vec3 plane, uint triangle) {
    // Within the guard band |v0| < 2^29 and a centre is below 2^23, so the differences fit
    // 32 bits and convert exactly as their 64-bit values would (AVX2 has no 64-bit
    // integer to float conversion).
    vec2 rel = vec2(float(px - v0.x), float(py - v0.y));
    precise float depth = max((plane.z + plane.x * rel.x) + plane.y * rel.y, 0.0);
    record_hit(uint(pixel.y) * view.extent.x + uint(pixel.x), depth, triangle, true);
    mark_segment(uint(pixel.y), uint(pixel.x));
}

// The next tile of a job, row by row through the primitive's tile rectangle.
void next_tile(inout ivec2 t, inout uint i, int rect_first_x, int rect_last_x) {
    i++;
    t.x++;
    if (t.x > rect_last_x) {
        t = ivec2(rect_first_x, t.y + 1);
    }
}

// The same for a triangle, with its three edge functions at the tile's first pixel
// centre carried along: one step right adds `step_x`, a step to the next row's first
// tile `step_row` (exact 64-bit sums, so the inner loop multiplies nothing).
void next_triangle_tile(inout ivec2 t, inout uint i, inout i64vec3 base, int rect_first_x, int rect_last_x,
                        i64vec3 step_x, i64vec3 step_row) {
    i++;
    t.x++;
    base += step_x;
    if (t.x > rect_last_x) {
        t = ivec2(rect_first_x, t.y + 1);
        base += step_row;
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

// Whether the polygon of up to MAX_POLY_VERTS edges covers no pixel centre of tile t: one
// of its edges is negative at every centre of the tile (a centre on an edge, e = 0, may be
// inside: not missed; the padding edges, A = B = 0 and C = 1, never miss).
bool polygon_tile_missed(ivec2 t, int A[MAX_POLY_VERTS], int B[MAX_POLY_VERTS], int64_t C[MAX_POLY_VERTS]) {
    bool missed = false;
    for (uint k = 0u; k < MAX_POLY_VERTS; k++) {
        missed = missed || tile_edge_max(t, A[k], B[k], C[k]) < 0;
    }
    return missed;
}

// Whether centre (px, py) is inside edge k: e > 0, or e = 0 on a top or left edge.
bool inside_edge(int A, int B, int64_t C, bool top_left, int px, int py) {
    int64_t e = int64_t(A) * int64_t(px) + int64_t(B) * int64_t(py) + C;
    return e > 0 || (e == 0 && top_left);
}

// Whether centre (px, py) is inside all MAX_POLY_VERTS edges of a polygon: no loop, so
// the limiter counts none of it (every edge is evaluated; none short-circuits).
// (MAX_POLY_VERTS is 8: constants.rs asserts it for this function.)
bool polygon_inside(int A[MAX_POLY_VERTS], int B[MAX_POLY_VERTS], int64_t C[MAX_POLY_VERTS],
                    bool tl[MAX_POLY_VERTS], int px, int py) {
    bvec4 lo = bvec4(inside_edge(A[0], B[0], C[0], tl[0], px, py), inside_edge(A[1], B[1], C[1], tl[1], px, py),
                     inside_edge(A[2], B[2], C[2], tl[2], px, py), inside_edge(A[3], B[3], C[3], tl[3], px, py));
    bvec4 hi = bvec4(inside_edge(A[4], B[4], C[4], tl[4], px, py), inside_edge(A[5], B[5], C[5], tl[5], px, py),
                     inside_edge(A[6], B[6], C[6], tl[6], px, py), inside_edge(A[7], B[7], C[7], tl[7], px, py));
    return all(lo) && all(hi);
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
    // work (an edge negative at the tile's corner where it is largest): the test is the
    // same for every invocation, so the skipping loop runs only its own few instructions,
    // where a pixel's test and hit would run masked.
    // A triangle's edge functions are carried from tile to tile by exact 64-bit additions
    // (next_triangle_tile): at the current tile's first pixel centre (`base`), where each
    // invocation adds its own pixel's offset and the tile test its edge's farthest corner.
    // The 64-bit multiplies, which AVX2 lacks, are made once a workgroup.
    ivec3 tA = ivec3(A[0], A[1], A[2]);
    ivec3 tB = ivec3(B[0], B[1], B[2]);
    bvec3 tTL = bvec3(top_left[0], top_left[1], top_left[2]);
    const int64_t tile_step = int64_t(TILE_SIZE) * int64_t(one);
    i64vec3 step_x = i64vec3(tA) * tile_step;
    i64vec3 step_row = i64vec3(tB) * tile_step - step_x * int64_t(width);
    ivec2 t = tile;
    ivec2 first_centre = t * int(TILE_SIZE) * one + one / 2;
    i64vec3 base = i64vec3(tA) * int64_t(first_centre.x) + i64vec3(tB) * int64_t(first_centre.y) +
                   i64vec3(C[0], C[1], C[2]);
    // The pixel's offset from the tile's first centre, and the corner of the tile where
    // each edge function is largest (the corner centre its coefficients' signs point to).
    ivec2 local = ivec2(gl_LocalInvocationID.xy) * one;
    i64vec3 pixel_offset = i64vec3(tA) * int64_t(local.x) + i64vec3(tB) * int64_t(local.y);
    // From one of the invocation's pixels to the next, ROW_STRIDE rows down.
    i64vec3 row_step = i64vec3(tB) * int64_t(ROW_STRIDE * one);
    const int64_t span = int64_t(TILE_SIZE - 1u) * int64_t(one);
    i64vec3 corner = i64vec3(max(tA, ivec3(0))) * span + i64vec3(max(tB, ivec3(0))) * span;
    uint i = first;
    for (;;) {
        while (n == 3u && i < last && any(lessThan(base + corner, i64vec3(0)))) {
            next_triangle_tile(t, i, base, rect_first.x, rect_last.x, step_x, step_row);
        }
        if (n != 3u || i >= last) {
            break;
        }
        ivec2 pixel = t * int(TILE_SIZE) + ivec2(gl_LocalInvocationID.xy);
        i64vec3 e = base + pixel_offset;
        [[unroll]] for (uint r = 0u; r < TILE_PATH_ROWS; r++) {
            bvec3 in3 = bvec3(e.x > 0 || (e.x == 0 && tTL.x), e.y > 0 || (e.y == 0 && tTL.y),
                              e.z > 0 || (e.z == 0 && tTL.z));
            if (all(in3) && all(lessThan(uvec2(pixel), view.extent))) {
                record_pixel(pixel, pixel.x * one + one / 2, pixel.y * one + one / 2, v0, plane, triangle);
            }
            e += row_step;
            pixel.y += ROW_STRIDE;
        }
        next_triangle_tile(t, i, base, rect_first.x, rect_last.x, step_x, step_row);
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
        [[unroll]] for (uint r = 0u; r < TILE_PATH_ROWS; r++) {
            int px = pixel.x * one + one / 2;
            int py = pixel.y * one + one / 2;
            if (polygon_inside(A, B, C, top_left, px, py) && all(lessThan(uvec2(pixel), view.extent))) {
                record_pixel(pixel, px, py, v0, plane, triangle);
            }
            pixel.y += ROW_STRIDE;
        }
        next_tile(t, i, rect_first.x, rect_last.x);
    }
}
#endif
