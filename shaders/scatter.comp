#version 460
// Pass 4, the scatter half of binning: one invocation per triangle appends its index to
// the list of every tile its bounding box touches, at slots reserved by the scan.
// The order inside a list may vary between runs; the raster result does not depend on it.
// When setup counted more entries than the lists hold, nothing is written (see lists_fit).
#include "common.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint i = linear_index();
    // Lists too small for this frame: the host grows them and renders it again.
    if (i >= scene.triangle_count || !lists_fit()) {
        return;
    }
    // From the last triangle to the first: where the atomics happen to run in invocation
    // order, the lists then hold higher indices first, so it is the raster's tie-break,
    // not the list order, that makes the lower index win a depth tie.
    uint t = scene.triangle_count - 1u - i;
    if (prims[t].count == 0u) {
        return;
    }
    ivec4 rect = prims[t].tile_rect;
    for (int ty = rect.y; ty <= rect.w; ty++) {
        for (int tx = rect.x; tx <= rect.z; tx++) {
            uint slot = atomicAdd(list_cursor[uint(ty) * view.tiles.x + uint(tx)], 1u);
            list_entries[slot] = t;
        }
    }
}
