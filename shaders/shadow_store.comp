#version 460
// After the raster passes rendered a shadow map's view (view.shadow_layer; the view
// constants are the light's): one invocation per texel stores, in the layer's part of the
// shadow atlas, the distance along the map's view to the surface the texel shows, or +inf
// where nothing was hit. See src/gpu/shadow.rs.
//
// The distance is where the texel centre's ray meets the plane of the triangle the
// visibility buffer holds there, not the rasterizer's interpolated depth: a triangle
// clipped close to the light (a wall running past a light just under the ceiling) has
// its depth plane evaluated hundreds of map widths from its clipped corners, and that
// depth is off by more than the bias, a moiré of false shadow. The ray meets the plane
// from nearby points, so the distance is as precise as the corners.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "surface.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint texel = linear_index();
    ShadowLayer s = shadow_layers[view.shadow_layer];
    if (texel >= s.size * s.size) {
        return;
    }
    uint64_t hit = visibility[texel];
    uint t = uint(hit);
    float near = s.near;
    float far = s.far;
    bool ortho = s.orthographic != 0u;
    // The rasterizer's depth, for a triangle whose plane the ray cannot meet. Orthographic:
    // depth is linear in distance; perspective (glam's perspective_rh):
    // z = far (d - near) / (d (far - near)).
    float z = uintBitsToFloat(uint(hit >> 32));   // NDC depth in [0, 1]
    float d = ortho ? near + z * (far - near) : near * far / (far - z * (far - near));
    if (t != NO_TRIANGLE) {
        vec3 A = texelFetch(world_texels, int(texelFetch(index_texels, int(3u * t)).x)).xyz;
        vec3 B = texelFetch(world_texels, int(texelFetch(index_texels, int(3u * t + 1u)).x)).xyz;
        vec3 C = texelFetch(world_texels, int(texelFetch(index_texels, int(3u * t + 2u)).x)).xyz;
        vec3 N = cross(B - A, C - A);
        // The texel centre's ray, from its point on the near plane to its point on the far.
        vec2 ndc = pixel_centre_ndc(uvec2(texel % s.size, texel / s.size));
        vec4 a = view.inv_view_proj * vec4(ndc, 0.0, 1.0);
        vec4 b = view.inv_view_proj * vec4(ndc, 1.0, 1.0);
        vec3 origin = a.xyz / a.w;
        vec3 dir = b.xyz / b.w - origin;
        float denom = dot(N, dir);
        if (!degenerate(A, B, C, N) && denom != 0.0) {
            vec3 p = origin + dir * (dot(N, A - origin) / denom);
            vec4 clip = s.view_proj * vec4(p, 1.0);
            float exact = ortho ? near + clip.z * (far - near) : clip.w;
            // The distance is linear across the triangle, so it lies between its corners':
            // a triangle nearly edge-on to the light, whose plane the ray meets far off,
            // keeps that range.
            vec4 row = ortho ? vec4(s.view_proj[0].z, s.view_proj[1].z, s.view_proj[2].z, s.view_proj[3].z)
                             : vec4(s.view_proj[0].w, s.view_proj[1].w, s.view_proj[2].w, s.view_proj[3].w);
            vec3 corner = vec3(dot(row, vec4(A, 1.0)), dot(row, vec4(B, 1.0)), dot(row, vec4(C, 1.0)));
            corner = ortho ? near + corner * (far - near) : corner;
            float lo = min(corner.x, min(corner.y, corner.z));
            float hi = max(corner.x, max(corner.y, corner.z));
            d = isnan(exact) || isinf(exact) ? d : clamp(exact, lo, hi);
        }
    }
    shadow_maps[s.first_texel + texel] = t == NO_TRIANGLE ? uintBitsToFloat(0x7F800000u) : d;
}
