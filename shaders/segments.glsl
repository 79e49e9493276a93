// The shading segments: SEGMENT_PIXELS pixels of a row, from a multiple of SEGMENT_PIXELS
// (the last of a row cut off at the image's edge), so that each lies within one screen
// tile; numbered row by row. The raster marks the segments it hits (mark_segments); the
// segments pass lists the marked ones from the front of segments[] and the others from
// its back, each as its first pixel (x, y), (y << 16) | x. The shading and background
// passes each take SHADE_SEGMENTS listed segments a workgroup, one invocation a pixel.
#ifndef SEGMENTS_GLSL
#define SEGMENTS_GLSL
#include "common.glsl"

// Segments of a row, and of the extent.
uint segment_row() {
    return (view.extent.x + SEGMENT_PIXELS - 1u) / SEGMENT_PIXELS;
}
uint segment_total() {
    return segment_row() * view.extent.y;
}

// The pixel this invocation of a shading or background workgroup takes: of the listed
// segment `SHADE_SEGMENTS * workgroup + local / SEGMENT_PIXELS` of the `count` listed
// (from the list's front, or with `from_back` from its back). Past the list's end, or
// past the image's, it takes the list's last segment or the image's last pixel: it runs
// to the end (so that a subgroup shares its light reads) and stores nothing (`stores`
// false).
uvec2 listed_pixel(uint count, bool from_back, out bool stores) {
    uint workgroup = gl_WorkGroupID.y * DISPATCH_ROW + gl_WorkGroupID.x;
    uint slot = workgroup * SHADE_SEGMENTS + gl_LocalInvocationID.x / SEGMENT_PIXELS;
    bool listed = slot < count;
    slot = min(slot, count - 1u);
    // The list holds the segment's first pixel (segments.comp): no division here.
    uint first = segments[from_back ? segment_total() - 1u - slot : slot];
    uvec2 pixel = uvec2((first & 0xFFFFu) + gl_LocalInvocationID.x % SEGMENT_PIXELS, first >> 16);
    stores = listed && pixel.x < view.extent.x;
    return min(pixel, view.extent - 1u);
}

// What the view asks to be stored of a pixel beside its color: its eye depth and packed
// normal, and each output plane. (The color image is cleared to the background before
// the raster; only the shading pass writes into it.)
void store_outputs(uint index, float depth, uint normal, vec3 color, vec3 albedo, vec2 uv) {
    if ((view.flags & VIEW_SURFACE) != 0u) {
        surface[index] = uvec2(floatBitsToUint(depth), normal);
    }
    store_hdr(index, color);
    store_albedo(index, albedo);
    store_uv(index, uv);
}

#endif
