// The raster's hits, for setup's small path and the tile path: the alpha cutout, the
// coverage count, the nearest hit, and the segments that shading then runs over.
#ifndef RASTER_GLSL
#define RASTER_GLSL
#include "common.glsl"
#include "texture.glsl"

// Whether the raster counts the primitives covering each pixel centre (SPEC_COUNT_COVERAGE).
layout(constant_id = SPEC_COUNT_COVERAGE) const uint COUNT_COVERAGE = 0u;

// Whether the raster tests each covered sample against its material's alpha cutout
// (SPEC_CUTOUT; the scene has some).
layout(constant_id = SPEC_CUTOUT) const uint CUTOUT = 0u;

// Whether triangle t's alpha cutout removes its sample at pixel p of the view (a camera's
// or a shadow map's). The sample's corner weights come from the triangle's clip-space
// corners: the point of the triangle whose homogeneous (x, y, w) is proportional to the
// pixel centre's NDC (x, y, 1) has weights proportional to the determinants of that centre
// with each pair of corners. That is perspective-correct in every view, orthographic
// ones included, and holds for a triangle the near plane clipped.
bool sample_cut_out(uint p, uint t) {
    vec4 cutout = texelFetch(material_texels, int(MATERIAL_TEXELS * texelFetch(tri_material_texels, int(t)).x + 5u));
    if (!(cutout.x > 0.0)) {
        return false;
    }
    uvec3 corner = uvec3(texelFetch(index_texels, int(3u * t)).x, texelFetch(index_texels, int(3u * t + 1u)).x,
                         texelFetch(index_texels, int(3u * t + 2u)).x);
    vec3 c0 = texelFetch(clip_texels, int(corner.x)).xyw;
    vec3 c1 = texelFetch(clip_texels, int(corner.y)).xyw;
    vec3 c2 = texelFetch(clip_texels, int(corner.z)).xyw;
    vec3 centre = vec3(pixel_centre_ndc(uvec2(p % view.extent.x, p / view.extent.x)), 1.0);
    vec3 w = vec3(dot(centre, cross(c1, c2)), dot(centre, cross(c2, c0)), dot(centre, cross(c0, c1)));
    float sum = w.x + w.y + w.z;
    w = sum != 0.0 ? w / sum : vec3(1.0 / 3.0);
    vec2 uv = mat3x2(vertex_uv(corner.x), vertex_uv(corner.y), vertex_uv(corner.z)) * w;
    float alpha = dot(w, vec3(vertex_color(corner.x).a, vertex_color(corner.y).a, vertex_color(corner.z).a));
    return cut_out(cutout, uv, alpha);
}

// One hit at pixel `p`: dropped where the triangle's alpha cutout removes it (when the
// scene has cutout), counted (when coverage is counted), and kept if it is the nearest so
// far (the atomic minimum of depth bits then id: ties go to the lower triangle index,
// whatever the order). Depth is clamped at 0; a hit beyond the far plane (depth > 1) is
// counted, not kept. With `read_first` the pixel is read before the atomic (below): the
// tile path's large triangles overlap deeply and gain from it; the small path's, which
// overlap less, do not (docs/experiments.md, "The small raster without the read before
// the atomic").
void record_hit(uint p, float depth, uint triangle, bool read_first) {
    if (CUTOUT != 0u && sample_cut_out(p, triangle)) {
        return;
    }
    if (COUNT_COVERAGE != 0u) {
        atomicAdd(coverage[p], 1u);
    }
    uint depth_bits = floatBitsToUint(depth);
    uint64_t key = (uint64_t(depth_bits) << 32) | uint64_t(triangle);
    // A plain read first: when something strictly nearer is already there (the common
    // case under overdraw) the atomic, a compare-and-swap loop per lane on a CPU, is
    // skipped. Only the depth word decides, and only when strictly nearer: whatever value
    // a racing (even torn) read returns, its depth word was written by some hit, and the
    // minimum can only be nearer still, so a skipped hit could never have won. Equal
    // depths go to the atomic, which applies the id tie-break.
    if (depth <= 1.0 && (!read_first || uint(visibility[p] >> 32) >= depth_bits)) {
        atomicMin(visibility[p], key);
    }
}

// Marks the segments of row y from pixel x0 to pixel x1 as hit: shading runs over them.
// A segment marked where no pixel shows a triangle is shaded all the same, and its pixels
// get what a miss gets (the background), so marking more than was hit is correct, only
// slower; every segment with a hit must be marked. A shadow map's view is never shaded,
// and its targets have no segments.
void mark_segments(uint y, uint x0, uint x1) {
    uint row = y * ((view.extent.x + SEGMENT_PIXELS - 1u) / SEGMENT_PIXELS);
    for (uint k = row + x0 / SEGMENT_PIXELS; k <= row + x1 / SEGMENT_PIXELS && (view.flags & VIEW_SHADOW_MAP) == 0u; k++) {
        segment_hits[k] = 1u;
    }
}

// The same for the one segment of pixel (x, y), without a loop (the tile path's form).
void mark_segment(uint y, uint x) {
    if ((view.flags & VIEW_SHADOW_MAP) == 0u) {
        segment_hits[y * ((view.extent.x + SEGMENT_PIXELS - 1u) / SEGMENT_PIXELS) + x / SEGMENT_PIXELS] = 1u;
    }
}
#endif
