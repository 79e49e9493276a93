#version 460
// The segments pass, between the raster (and light culling) and shading: one invocation
// per SEGMENT_GROUP segments (segments.glsl) lists those the raster marked as hit at the
// front of segments[], the others at its back. Shading then runs over the first list only
// and the background pass over the second, so that a frame's shading costs what its
// covered segments cost: llvmpipe runs a branch's body for every lane, taken or not, and
// only a dispatch that leaves the empty pixels out skips them.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "segments.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint total = segment_total();
    uint first = linear_index() * SEGMENT_GROUP;
    if (first >= total) {
        return;
    }
    uint end = min(first + SEGMENT_GROUP, total);
    uint hits = 0u;
    for (uint k = first; k < end; k++) {
        hits += segment_hits[k] != 0u ? 1u : 0u;
    }
    // One atomic a list for the whole group.
    uint hit = atomicAdd(hit_segments, hits);
    uint miss = atomicAdd(miss_segments, (end - first) - hits);
    // Each listed as its first pixel (x, y): the passes that read the list then need no
    // division per pixel.
    uint row = segment_row();
    for (uint k = first; k < end; k++) {
        uint y = k / row;
        uint entry = (y << 16) | ((k - y * row) * SEGMENT_PIXELS);
        if (segment_hits[k] != 0u) {
            segments[hit++] = entry;
        } else {
            segments[total - 1u - miss++] = entry;
        }
    }
}
