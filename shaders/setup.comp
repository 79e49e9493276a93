#version 460
// Pass 2, triangle setup and the small path: one invocation per triangle. Culls
// degenerate and off-screen triangles, and rasterizes a small one that needs no clipping
// right here; the others (to clip, or large) it lists for the large setup
// (setup_large.comp), which runs over the list alone. llvmpipe runs every branch's body
// for all eight lanes whether or not one takes it, so clipping and queueing for the tile
// path, in this pass, would cost every group of eight triangles what they cost one.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "setup.glsl"

layout(local_size_x = LINEAR_WG) in;

void list_large(uint t) {
    uint slot = atomicAdd(large_count, 1u);
    if (slot < uint(imageSize(large_triangles))) {
        imageStore(large_triangles, int(slot), uvec4(t));
    }
}

void main() {
    uint t = linear_index();
    if (t >= scene.triangle_count) {
        return;
    }
    vec4 c[3];
    if (!corners_in_view(t, c)) {
        return;
    }
    if (planes_outside(c) != 0u) {
        list_large(t);
        return;
    }
    // The large setup's steps for a triangle that needs no clipping, written out for three
    // corners (the same operations in the same order, so the same bits).
    ivec2 v0 = snap(c[0]);
    ivec2 v1 = snap(c[1]);
    ivec2 v2 = snap(c[2]);
    if (v0 == v1 || v1 == v2 || v2 == v0) {
        return;   // two corners on one grid point: no pixel passes an edge of length zero
    }
    float z0 = ndc_depth(c[0]);
    float z1 = ndc_depth(c[1]);
    float z2 = ndc_depth(c[2]);
    int64_t area = (int64_t(v0.x) * int64_t(v1.y) - int64_t(v0.y) * int64_t(v1.x)) +
                   (int64_t(v1.x) * int64_t(v2.y) - int64_t(v1.y) * int64_t(v2.x)) +
                   (int64_t(v2.x) * int64_t(v0.y) - int64_t(v2.y) * int64_t(v0.x));
    if (area == 0) {
        return;   // degenerate after snapping
    }
    if (culled_as_back_face(t, area)) {
        return;
    }
    if (area < 0) {
        // The large setup reverses the corners' order: (v2, v1, v0).
        ivec2 s = v0;
        v0 = v2;
        v2 = s;
        float sz = z0;
        z0 = z2;
        z2 = sz;
        area = -area;
    }
    vec3 depth_plane = depth_plane_of(v0, v1, v2, z0, z1, z2, area);
    ivec2 lo = min(min(v0, v1), v2);
    ivec2 hi = max(max(v0, v1), v2);
    ivec2 px_lo;
    ivec2 px_hi;
    if (!pixel_bounds(lo, hi, px_lo, px_hi)) {
        return;   // off-screen, or between pixel centres
    }
    if (!small_bounds(lo, hi)) {
        list_large(t);
        return;
    }
    raster_small(t, v0, v1, v2, depth_plane, px_lo, px_hi);
}
