#version 460
// After the raster passes rendered a shadow map's view (view.shadow_layer; the view
// constants are the light's): one invocation per texel turns the visibility buffer's
// depth into the distance along the map's view, or +inf where nothing was hit, and stores
// it in the layer's part of the shadow atlas. See src/gpu/shadow.rs.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint texel = linear_index();
    ShadowLayer s = shadow_layers[view.shadow_layer];
    if (texel >= s.size * s.size) {
        return;
    }
    uint64_t hit = visibility[texel];
    float z = uintBitsToFloat(uint(hit >> 32));   // NDC depth in [0, 1]
    float near = s.near;
    float far = s.far;
    // Orthographic: depth is linear in distance; perspective (glam's perspective_rh):
    // z = far (d - near) / (d (far - near)).
    float d = s.orthographic != 0u ? near + z * (far - near) : near * far / (far - z * (far - near));
    shadow_maps[s.first_texel + texel] = uint(hit) == NO_TRIANGLE ? uintBitsToFloat(0x7F800000u) : d;
}
