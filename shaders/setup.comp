#version 460
// Pass 2, triangle setup and the small path: one invocation per triangle.
// Clips against the near plane (and the guard band, when a vertex is beyond it), snaps to
// fixed point, culls degenerate and off-screen triangles; rasterizes a small triangle
// itself, and queues a large one (or a clipped polygon) with its jobs for the tile path.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "raster.glsl"

layout(local_size_x = LINEAR_WG) in;

// Every float operation here is `precise` and written out in a fixed order (no dot(),
// mix() or round(), whose evaluation order or rounding is the implementation's), so the
// CPU reference backend can repeat it bit for bit and agree on every snapped vertex.

// Signed distance of clip-space point c to clip plane k; inside where >= 0.
// 0: near (z >= 0, the depth range starts at 0); 1-4: the guard band, |x| <= g.x w, |y| <= g.y w.
float plane_distance(uint k, vec4 c) {
    vec2 g = view.guard.xy;
    precise float d;
    switch (k) {
        case 0u: d = c.z; break;
        case 1u: d = c.x + g.x * c.w; break;
        case 2u: d = g.x * c.w - c.x; break;
        case 3u: d = c.y + g.y * c.w; break;
        default: d = g.y * c.w - c.y; break;
    }
    return d;
}

// Lexicographic order on clip positions. The intersection of an edge with a plane is
// always computed from its lesser end, so two triangles sharing an edge get bit-identical
// clipped vertices and stay watertight.
bool less_than(vec4 a, vec4 b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.w < b.w;
}

vec4 intersect(vec4 a, vec4 b, uint plane) {
    if (less_than(b, a)) {
        vec4 t = a; a = b; b = t;
    }
    precise float da = plane_distance(plane, a);
    precise float db = plane_distance(plane, b);
    precise float t = da / (da - db);
    precise vec4 p = a + t * (b - a);
    return p;
}

vec4 poly[MAX_POLY_VERTS];
uint poly_count;

// Sutherland-Hodgman against one plane, in place.
void clip_against(uint plane) {
    vec4 result[MAX_POLY_VERTS];
    uint n = 0u;
    for (uint k = 0u; k < poly_count; k++) {
        vec4 a = poly[k];
        vec4 b = poly[(k + 1u) % poly_count];
        bool a_in = plane_distance(plane, a) >= 0.0;
        bool b_in = plane_distance(plane, b) >= 0.0;
        if (a_in && n < MAX_POLY_VERTS) {
            result[n++] = a;
        }
        if (a_in != b_in && n < MAX_POLY_VERTS) {
            result[n++] = intersect(a, b, plane);
        }
    }
    poly = result;
    poly_count = n;
}

// The small path: one invocation walks the pixel centres of a triangle's bounding box
// (at most SMALL_PX on a side). The vertices span at most SMALL_PX pixels, so every edge
// function, evaluated relative to a vertex, stays below 2^29 in magnitude: exact in 32-bit
// integers, with the same top-left rule and depth plane as the tile path.
void raster_small(uint t, ivec2 a, ivec2 b, ivec2 c, vec3 plane, ivec2 px_lo, ivec2 px_hi) {
    const int one = int(1u << SUBPIXEL_BITS);
    ivec3 dx = ivec3(b.x - a.x, c.x - b.x, a.x - c.x);
    ivec3 dy = ivec3(b.y - a.y, c.y - b.y, a.y - c.y);
    ivec3 ox = ivec3(a.x, b.x, c.x);
    ivec3 oy = ivec3(a.y, b.y, c.y);
    bvec3 top_left = bvec3((dy.x == 0 && dx.x > 0) || dy.x < 0,
                           (dy.y == 0 && dx.y > 0) || dy.y < 0,
                           (dy.z == 0 && dx.z > 0) || dy.z < 0);
    ivec2 c0 = px_lo * one + one / 2;   // the first pixel centre, fixed point
    ivec3 e_row = dx * (c0.y - oy) - dy * (c0.x - ox);
    ivec3 e = e_row;
    ivec3 step_x = -dy * one;
    ivec3 step_y = dx * one;
    // The bounding box's segments, row by row, are shaded (a few pixels more than the
    // triangle covers; marking each hit instead costs a store per pixel walked).
    for (uint y = uint(px_lo.y); y <= uint(px_hi.y); y++) {
        mark_segments(y, uint(px_lo.x), uint(px_hi.x));
    }
    ivec2 p = px_lo;
    uint row = uint(p.y) * view.extent.x;
    for (;;) {
        bvec3 inside = bvec3(e.x > 0 || (e.x == 0 && top_left.x),
                             e.y > 0 || (e.y == 0 && top_left.y),
                             e.z > 0 || (e.z == 0 && top_left.z));
        if (all(inside)) {
            vec2 rel = vec2(float(p.x * one + one / 2 - a.x), float(p.y * one + one / 2 - a.y));
            precise float depth = max((plane.z + plane.x * rel.x) + plane.y * rel.y, 0.0);
            record_hit(row + uint(p.x), depth, t);
        }
        if (p.x < px_hi.x) {
            p.x++;
            e += step_x;
        } else if (p.y < px_hi.y) {
            p = ivec2(px_lo.x, p.y + 1);
            row += view.extent.x;
            e_row += step_y;
            e = e_row;
        } else {
            break;
        }
    }
}

void main() {
    uint t = linear_index();
    if (t >= scene.triangle_count) {
        return;
    }
    // Through texel buffers: on llvmpipe a fetch is a gather, a storage-buffer read at a
    // per-triangle index a masked scalar load per lane and word.
    vec4 c[3];
    for (uint k = 0u; k < 3u; k++) {
        c[k] = texelFetch(clip_texels, int(texelFetch(index_texels, int(3u * t + k)).x));
    }

    // Non-finite positions (from overflowing transforms) have no place on screen.
    for (uint k = 0u; k < 3u; k++) {
        if (any(isnan(c[k])) || any(isinf(c[k]))) {
            return;
        }
    }

    // Trivial reject: all three vertices outside one frustum plane (near, far, sides).
    bvec3 out_near = bvec3(c[0].z < 0.0, c[1].z < 0.0, c[2].z < 0.0);
    bvec3 out_far = bvec3(c[0].z > c[0].w, c[1].z > c[1].w, c[2].z > c[2].w);
    bvec3 out_l = bvec3(c[0].x < -c[0].w, c[1].x < -c[1].w, c[2].x < -c[2].w);
    bvec3 out_r = bvec3(c[0].x > c[0].w, c[1].x > c[1].w, c[2].x > c[2].w);
    bvec3 out_b = bvec3(c[0].y < -c[0].w, c[1].y < -c[1].w, c[2].y < -c[2].w);
    bvec3 out_t = bvec3(c[0].y > c[0].w, c[1].y > c[1].w, c[2].y > c[2].w);
    if (all(out_near) || all(out_far) || all(out_l) || all(out_r) || all(out_b) || all(out_t)) {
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
    uint outside = 0u;
    for (uint plane = 0u; plane < 5u; plane++) {
        bool any_out = plane_distance(plane, c[0]) < 0.0 || plane_distance(plane, c[1]) < 0.0 ||
                       plane_distance(plane, c[2]) < 0.0;
        outside |= any_out ? 1u << plane : 0u;
    }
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
    const float one = float(1u << SUBPIXEL_BITS);
    ivec2 v[MAX_POLY_VERTS];
    precise float z[MAX_POLY_VERTS];
    uint n = 0u;
    for (uint k = 0u; k < poly_count; k++) {
        precise vec2 s = ndc_to_screen(vec2(poly[k].x / poly[k].w, poly[k].y / poly[k].w));
        precise vec2 snapped = floor(s * one + 0.5);
        // A vertex on a clip plane, or two clipped vertices closer than the grid, snap to
        // one point; a zero-length edge would reject every pixel, so drop repeats.
        ivec2 q = ivec2(snapped);
        if (n == 0u || q != v[n - 1u]) {
            v[n] = q;
            z[n] = poly[k].z / poly[k].w;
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
    uint object = vertices[indices[3u * t]].object;
    bool culls = (objects[object].flags & OBJECT_CULL_BACK_FACES) != 0u && (view.flags & VIEW_SHADOW_MAP) == 0u;
    if (area > 0 && culls) {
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

    // NDC depth is affine in screen space. Its gradient comes from the fan triangle
    // (v0, vk, vk+1) of largest area, and it is evaluated relative to v0, so tiny
    // triangles keep full precision (no large constant term to cancel).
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
    vec2 d1 = vec2(v[best] - v[0]);
    vec2 d2 = vec2(v[best + 1u] - v[0]);
    precise float dz1 = z[best] - z[0];
    precise float dz2 = z[best + 1u] - z[0];
    float det = float(best_area);
    precise vec3 depth_plane = vec3((dz1 * d2.y - dz2 * d1.y) / det, (d1.x * dz2 - d2.x * dz1) / det, z[0]);

    // Pixels whose centres can lie inside: centre x*one + one/2 within [min, max].
    ivec2 lo = v[0];
    ivec2 hi = v[0];
    for (uint k = 1u; k < poly_count; k++) {
        lo = min(lo, v[k]);
        hi = max(hi, v[k]);
    }
    int half_px = int(1u << (SUBPIXEL_BITS - 1u));
    ivec2 px_lo = (lo - half_px + int(one) - 1) >> int(SUBPIXEL_BITS);   // ceil
    ivec2 px_hi = (hi - half_px) >> int(SUBPIXEL_BITS);                  // floor
    px_lo = max(px_lo, ivec2(0));
    px_hi = min(px_hi, ivec2(view.extent) - 1);
    if (any(greaterThan(px_lo, px_hi))) {
        return;   // off-screen, or between pixel centres
    }
    // Small triangles are rasterized right here, one invocation each; large ones and
    // clipped polygons are queued for the tile path.
    if (poly_count == 3u && all(lessThanEqual(hi - lo, ivec2(SMALL_PX << SUBPIXEL_BITS)))) {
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
