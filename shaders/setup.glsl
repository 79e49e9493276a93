// Triangle setup, shared by its two passes (setup.comp and setup_large.comp): clipping
// against the near plane and the guard band, snapping to fixed point, the depth plane, the
// pixel bounds, and the small path's raster.
#ifndef SETUP_GLSL
#define SETUP_GLSL
#include "raster.glsl"

// The triangles setup leaves to the large setup (those to clip, and the large ones), as
// setup listed them (large_count in the queue). It holds an entry for every triangle of the
// scene, so a frame never overflows it.
layout(set = SET_TARGETS, binding = B_LARGE_TRIANGLES, r32ui) uniform uimageBuffer large_triangles;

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

// A clip-space corner snapped to the fixed-point screen grid, and its NDC depth.
ivec2 snap(vec4 c) {
    const float one = float(1u << SUBPIXEL_BITS);
    precise vec2 s = ndc_to_screen(vec2(c.x / c.w, c.y / c.w));
    precise vec2 snapped = floor(s * one + 0.5);
    return ivec2(snapped);
}

float ndc_depth(vec4 c) {
    precise float z = c.z / c.w;
    return z;
}

// Whether triangle t is culled as a back face: `area` is twice its signed snapped area,
// positive for a face wound clockwise on screen (rows grow downward).
bool culled_as_back_face(uint t, int64_t area) {
    uint object = vertices[indices[3u * t]].object;
    bool culls = (objects[object].flags & OBJECT_CULL_BACK_FACES) != 0u && (view.flags & VIEW_SHADOW_MAP) == 0u;
    return area > 0 && culls;
}

// NDC depth is affine in screen space: its gradient from the triangle (v0, v1, v2) of twice
// the area `area` (> 0), evaluated relative to v0, so that tiny triangles keep full
// precision (no large constant term to cancel). (slope x, slope y, depth at v0.)
vec3 depth_plane_of(ivec2 v0, ivec2 v1, ivec2 v2, float z0, float z1, float z2, int64_t area) {
    vec2 d1 = vec2(v1 - v0);
    vec2 d2 = vec2(v2 - v0);
    precise float dz1 = z1 - z0;
    precise float dz2 = z2 - z0;
    float det = float(area);
    precise vec3 plane = vec3((dz1 * d2.y - dz2 * d1.y) / det, (d1.x * dz2 - d2.x * dz1) / det, z0);
    return plane;
}

// The pixels whose centres can lie inside the fixed-point bounds [lo, hi] (centre
// x*one + one/2 within them), clamped to the view; false when there are none (off-screen,
// or between pixel centres).
bool pixel_bounds(ivec2 lo, ivec2 hi, out ivec2 px_lo, out ivec2 px_hi) {
    const int one = int(1u << SUBPIXEL_BITS);
    int half_px = int(1u << (SUBPIXEL_BITS - 1u));
    px_lo = (lo - half_px + one - 1) >> int(SUBPIXEL_BITS);   // ceil
    px_hi = (hi - half_px) >> int(SUBPIXEL_BITS);             // floor
    px_lo = max(px_lo, ivec2(0));
    px_hi = min(px_hi, ivec2(view.extent) - 1);
    return !any(greaterThan(px_lo, px_hi));
}

// Whether a triangle of fixed-point bounds [lo, hi] takes the small path.
bool small_bounds(ivec2 lo, ivec2 hi) {
    return all(lessThanEqual(hi - lo, ivec2(SMALL_PX << SUBPIXEL_BITS)));
}

// The three clip-space corners of triangle t; false if one is not finite (an overflowing
// transform: nothing of it has a place on screen) or all lie outside one frustum plane.
bool corners_in_view(uint t, out vec4 c[3]) {
    // Through texel buffers: on llvmpipe a fetch is a gather, a storage-buffer read at a
    // per-triangle index a masked scalar load per lane and word.
    for (uint k = 0u; k < 3u; k++) {
        c[k] = texelFetch(clip_texels, int(texelFetch(index_texels, int(3u * t + k)).x));
    }
    for (uint k = 0u; k < 3u; k++) {
        if (any(isnan(c[k])) || any(isinf(c[k]))) {
            return false;
        }
    }
    // Trivial reject: all three vertices outside one frustum plane (near, far, sides).
    bvec3 out_near = bvec3(c[0].z < 0.0, c[1].z < 0.0, c[2].z < 0.0);
    bvec3 out_far = bvec3(c[0].z > c[0].w, c[1].z > c[1].w, c[2].z > c[2].w);
    bvec3 out_l = bvec3(c[0].x < -c[0].w, c[1].x < -c[1].w, c[2].x < -c[2].w);
    bvec3 out_r = bvec3(c[0].x > c[0].w, c[1].x > c[1].w, c[2].x > c[2].w);
    bvec3 out_b = bvec3(c[0].y < -c[0].w, c[1].y < -c[1].w, c[2].y < -c[2].w);
    bvec3 out_t = bvec3(c[0].y > c[0].w, c[1].y > c[1].w, c[2].y > c[2].w);
    return !(all(out_near) || all(out_far) || all(out_l) || all(out_r) || all(out_b) || all(out_t));
}

// The clip planes (near, guard band) some corner of c lies outside of, as bits 0-4.
uint planes_outside(vec4 c[3]) {
    uint outside = 0u;
    for (uint plane = 0u; plane < 5u; plane++) {
        bool any_out = plane_distance(plane, c[0]) < 0.0 || plane_distance(plane, c[1]) < 0.0 ||
                       plane_distance(plane, c[2]) < 0.0;
        outside |= any_out ? 1u << plane : 0u;
    }
    return outside;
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
            record_hit(row + uint(p.x), depth, t, false);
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

#endif
