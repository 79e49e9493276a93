#version 460
// The background pass, beside shading, only for views that store an output plane: one
// invocation per pixel of the segments the raster hit nowhere (segments.comp lists them
// at the back of segments[]) stores what the view asks of a pixel where nothing is hit,
// as the shading pass stores it for a miss: eye depth 0 with no normal, the background as
// the linear color, no albedo. (Their color is the cleared image's; a view that stores
// the surface alone skips this pass, since the host reads the surface of hit pixels only.)
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "segments.glsl"

layout(local_size_x = SHADE_WG) in;

void main() {
    bool stores;
    uvec2 pixel = listed_pixel(miss_segments, true, stores);
    if (stores) {
        store_outputs(pixel.y * view.extent.x + pixel.x, 0.0, 0u, scene.background.rgb, vec3(0.0), vec2(0.0));
    }
}
