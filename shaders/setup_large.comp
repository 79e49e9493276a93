#version 460
// Pass 2b, the large setup: one invocation per triangle setup listed (large_triangles),
// those to clip and the large ones. Clips against the near plane (and the guard band,
// when a vertex is beyond it), snaps to fixed point, culls degenerate and off-screen
// polygons; rasterizes a small one itself (a clipped triangle can be small), and queues a
// large one (or a clipped polygon) with its jobs for the tile path. Dispatched indirectly
// over the list (large_queue.comp).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "setup.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint listed = linear_index();
    // (The list holds every triangle of the scene, so setup never lists past its end; the
    // host refuses a count that did.)
    if (listed >= large_count || listed >= uint(imageSize(large_triangles))) {
        return;
    }
    uint t = imageLoad(large_triangles, int(listed)).x;
    vec4 c[3];
    if (!corners_in_view(t, c)) {
        return;
    }

    poly[0] = c[0];
    poly[1] = c[1];
    poly[2] = c[2];
    poly_count = 3u;
    // The planes some corner lies outside of, clipped against in order. A loop over those
    // alone: llvmpipe runs a branch's body whether or not a lane takes it, and skips a
    // loop's body only once no lane of the eight is left in it, so a loop over all five
    // planes ran the clipping code five times for every triangle (most need none).
    uint outside = planes_outside(c);
    while (outside != 0u) {
        uint plane = uint(findLSB(outside));
        outside &= outside - 1u;
        // Clipping against an earlier plane may have moved every corner inside this one.
        bool any_out = false;
        for (uint j = 0u; j < poly_count; j++) {
            any_out = any_out || plane_distance(plane, poly[j]) < 0.0;
        }
        if (any_out) {
            clip_against(plane);
        }
    }
    if (poly_count < 3u) {
        return;
    }

    // Snap to fixed point.
    ivec2 v[MAX_POLY_VERTS];
    float z[MAX_POLY_VERTS];
    uint n = 0u;
    for (uint k = 0u; k < poly_count; k++) {
        // A vertex on a clip plane, or two clipped vertices closer than the grid, snap to
        // one point; a zero-length edge would reject every pixel, so drop repeats.
        ivec2 q = snap(poly[k]);
        if (n == 0u || q != v[n - 1u]) {
            v[n] = q;
            z[n] = ndc_depth(poly[k]);
            n++;
        }
    }
    if (n > 1u && v[n - 1u] == v[0]) {
        n--;
    }
    poly_count = n;
    if (poly_count < 3u) {
        return;
    }
    // Twice the signed area; positive means the edge functions are positive inside.
    int64_t area = 0;
    for (uint k = 0u; k < poly_count; k++) {
        ivec2 a = v[k];
        ivec2 b = v[(k + 1u) % poly_count];
        area += int64_t(a.x) * int64_t(b.y) - int64_t(a.y) * int64_t(b.x);
    }
    if (area == 0) {
        return;   // degenerate after snapping
    }
    // Rows grow downward, so a polygon wound counter-clockwise on screen (a front face)
    // has a negative area here.
    if (culled_as_back_face(t, area)) {
        return;
    }
    if (area < 0) {
        for (uint k = 0u; k < poly_count / 2u; k++) {
            ivec2 s = v[k];
            v[k] = v[poly_count - 1u - k];
            v[poly_count - 1u - k] = s;
            float sz = z[k];
            z[k] = z[poly_count - 1u - k];
            z[poly_count - 1u - k] = sz;
        }
    }

    // The depth plane from the fan triangle (v0, vk, vk+1) of largest area.
    uint best = 1u;
    int64_t best_area = 0;
    for (uint k = 1u; k + 1u < poly_count; k++) {
        ivec2 d1 = v[k] - v[0];
        ivec2 d2 = v[k + 1u] - v[0];
        int64_t a = int64_t(d1.x) * int64_t(d2.y) - int64_t(d1.y) * int64_t(d2.x);
        if (a > best_area) {
            best_area = a;
            best = k;
        }
    }
    vec3 depth_plane = depth_plane_of(v[0], v[best], v[best + 1u], z[0], z[best], z[best + 1u], best_area);

    // Pixels whose centres can lie inside: centre x*one + one/2 within [min, max].
    ivec2 lo = v[0];
    ivec2 hi = v[0];
    for (uint k = 1u; k < poly_count; k++) {
        lo = min(lo, v[k]);
        hi = max(hi, v[k]);
    }
    ivec2 px_lo;
    ivec2 px_hi;
    if (!pixel_bounds(lo, hi, px_lo, px_hi)) {
        return;   // off-screen, or between pixel centres
    }
    // A small triangle is rasterized right here; a large one, or a clipped polygon, is
    // queued for the tile path.
    if (poly_count == 3u && small_bounds(lo, hi)) {
        raster_small(t, v[0], v[1], v[2], depth_plane, px_lo, px_hi);
        return;
    }
    ivec4 rect = ivec4(px_lo / int(TILE_SIZE), px_hi / int(TILE_SIZE));
    uint tiles = uint(rect.z - rect.x + 1) * uint(rect.w - rect.y + 1);
    uint job_total = (tiles + JOB_TILES - 1u) / JOB_TILES;
    uint slot = atomicAdd(prim_count, 1u);
    uint first_job = atomicAdd(job_count, job_total);
    if (first_job > 0xFFFFFFFFu - job_total) {
        atomicOr(wrapped, 1u);   // the host refuses a wrapped count
    }
    uint job_room = uint(jobs.length());
    if (slot >= uint(prims.length()) || job_total > job_room || first_job > job_room - job_total) {
        return;   // too little room this frame: the host grows the buffers and renders it again
    }
    for (uint k = 0u; k < MAX_POLY_VERTS; k++) {
        prims[slot].v[k] = k < poly_count ? v[k] : ivec2(0);
    }
    prims[slot].depth_slope = depth_plane.xy;
    prims[slot].depth_origin = depth_plane.z;
    prims[slot].tile_first = rect.xy;
    prims[slot].tile_last = rect.zw;
    prims[slot].count = poly_count;
    prims[slot].triangle = t;
    // At most 2^20 tiles (a 16384-pixel square) / JOB_TILES iterations: far below the
    // 65 535 at which llvmpipe's loop limiter would cut a loop short.
    for (uint j = 0u; j < job_total; j++) {
        jobs[first_job + j] = Job(slot, j * JOB_TILES);
    }
}
