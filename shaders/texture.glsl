// Textures and vertex colours, as docs/lighting-model.md ("Textures and vertex colours")
// defines them, for the compute shading pass and the graphics pipeline's fragment stage.
// A texel is decoded from sRGB to linear before it is filtered; the level of detail comes
// from the footprint of a pixel in texels, which the caller gives as the derivatives of
// the texture coordinates along the image's x and y.
#ifndef TEXTURE_GLSL
#define TEXTURE_GLSL
#include "common.glsl"

layout(set = SET_SCENE, binding = B_TEXTURE_TABLE) uniform usamplerBuffer texture_table;
layout(set = SET_SCENE, binding = B_TEXTURE_TEXELS) uniform usamplerBuffer texture_texels;
layout(set = SET_SCENE, binding = B_VERTEX_UV_TEXELS) uniform samplerBuffer vertex_uv_texels;
layout(set = SET_SCENE, binding = B_VERTEX_COLOR_TEXELS) uniform usamplerBuffer vertex_color_texels;

// The surface data the shading may need (SPEC_SURFACES): the scene's SURFACE_BITS
// (textures, texture coordinates, vertex colours, each map slot) where the compute pass
// specializes it, else all of them, and the scene's flags decide.
layout(constant_id = SPEC_SURFACES) const uint SHADE_SURFACES = SURFACE_BITS;

bool scene_has(uint bit) {
    return (SHADE_SURFACES & bit) != 0u && (scene.flags & bit) != 0u;
}

// Texel (x, y), already wrapped, of a level (first texel, width, height) in linear RGBA:
// decoded from sRGB at upload, four unorm16 channels.
vec4 texel_at(uvec4 level, ivec2 xy) {
    uvec2 c = texelFetch(texture_texels, int(level.x + uint(xy.y) * level.y + uint(xy.x))).xy;
    return vec4(unpackUnorm2x16(c.x), unpackUnorm2x16(c.y));
}

// A texel coordinate wrapped into [0, n) by a TEX_WRAP_* mode, as Vulkan's samplers do.
int wrap_coord(int i, int n, uint mode) {
    int repeat = i - n * int(floor(float(i) / float(n)));
    int period = i - 2 * n * int(floor(float(i) / float(2 * n)));
    int mirror = period < n ? period : 2 * n - 1 - period;
    return mode == TEX_WRAP_CLAMP ? clamp(i, 0, n - 1) : (mode == TEX_WRAP_MIRROR ? mirror : repeat);
}

ivec2 wrap_texel(ivec2 xy, ivec2 size, uint flags) {
    return ivec2(wrap_coord(xy.x, size.x, flags & 3u), wrap_coord(xy.y, size.y, (flags >> TEX_WRAP_V_SHIFT) & 3u));
}

// One level at texture coordinates uv, nearest or bilinear.
vec4 sample_level(uvec4 level, vec2 uv, bool linear, uint flags) {
    ivec2 size = ivec2(level.yz);
    vec2 t = uv * vec2(size);
    vec2 f = t - 0.5;
    vec2 base = floor(f);
    vec2 a = f - base;
    ivec2 i0 = linear ? ivec2(base) : ivec2(floor(t));
    vec4 t00 = texel_at(level, wrap_texel(i0, size, flags));
    vec4 t10 = texel_at(level, wrap_texel(i0 + ivec2(1, 0), size, flags));
    vec4 t01 = texel_at(level, wrap_texel(i0 + ivec2(0, 1), size, flags));
    vec4 t11 = texel_at(level, wrap_texel(i0 + ivec2(1, 1), size, flags));
    vec4 bilinear = mix(mix(t00, t10, a.x), mix(t01, t11, a.x), a.y);
    return linear ? bilinear : t00;
}

// Texture map `map` (its number in the texture table) at mesh coordinates uv, whose
// derivatives along the image's x and y are dx and dy: the map's transform applied, the
// level of detail λ = log2 of the larger footprint side in level-0 texels, then the
// sampler's filters (magnification at λ ≤ 0).
vec4 sample_map(uint map, vec2 uv, vec2 dx, vec2 dy) {
    uvec4 head = texelFetch(texture_table, int(3u * map));
    vec3 r0 = uintBitsToFloat(texelFetch(texture_table, int(3u * map + 1u)).xyz);
    vec3 r1 = uintBitsToFloat(texelFetch(texture_table, int(3u * map + 2u)).xyz);
    vec2 st = vec2(dot(r0, vec3(uv, 1.0)), dot(r1, vec3(uv, 1.0)));
    vec2 sdx = vec2(dot(r0.xy, dx), dot(r1.xy, dx));
    vec2 sdy = vec2(dot(r0.xy, dy), dot(r1.xy, dy));
    uint flags = head.z;
    float q = float(head.y - 1u);
    uvec4 level0 = texelFetch(texture_table, int(head.x));
    vec2 size = vec2(level0.yz);
    float rho = max(length(sdx * size), length(sdy * size));
    float lambda = log2(rho);   // -inf for a zero footprint; NaN for a non-finite one
    bool magnify = !(lambda > 0.0);
    lambda = isnan(lambda) ? q : clamp(lambda, 0.0, q);
    bool mipmapped = (flags & (TEX_MIP_NEAREST | TEX_MIP_LINEAR)) != 0u;
    bool linear = (flags & (magnify ? TEX_MAG_LINEAR : TEX_MIN_LINEAR)) != 0u;
    // Vulkan's level choice: nearest level ceil(λ + 0.5) − 1; linear: floor(λ) and the next.
    float lo = (flags & TEX_MIP_LINEAR) != 0u ? floor(lambda) : max(ceil(lambda + 0.5) - 1.0, 0.0);
    lo = magnify || !mipmapped ? 0.0 : lo;
    float hi = min(lo + 1.0, q);
    float blend = (flags & TEX_MIP_LINEAR) != 0u && !magnify ? lambda - lo : 0.0;
    vec4 a = sample_level(texelFetch(texture_table, int(head.x + uint(lo))), st, linear, flags);
    vec4 b = sample_level(texelFetch(texture_table, int(head.x + uint(hi))), st, linear, flags);
    return blend > 0.0 ? mix(a, b, blend) : a;
}

// Texture map `map` at mesh coordinates uv on its level 0 with its magnification filter:
// what the alpha cutout samples, so that a surface is cut alike from every view and at
// every footprint (docs/lighting-model.md, "Alpha cutout").
vec4 sample_map_base(uint map, vec2 uv) {
    uvec4 head = texelFetch(texture_table, int(3u * map));
    vec3 r0 = uintBitsToFloat(texelFetch(texture_table, int(3u * map + 1u)).xyz);
    vec3 r1 = uintBitsToFloat(texelFetch(texture_table, int(3u * map + 2u)).xyz);
    vec2 st = vec2(dot(r0, vec3(uv, 1.0)), dot(r1, vec3(uv, 1.0)));
    return sample_level(texelFetch(texture_table, int(head.x)), st, (head.z & TEX_MAG_LINEAR) != 0u, head.z);
}

// Whether a material's alpha cutout (its `cutout`: cutoff, alpha factor, alpha map + 1)
// removes the surface point at texture coordinates uv with vertex colour alpha
// `vertex_alpha`: alpha = factor × the map's alpha × vertex alpha, below the cutoff.
bool cut_out(vec4 cutout, vec2 uv, float vertex_alpha) {
    float alpha = cutout.y * vertex_alpha;
    if (cutout.z > 0.0) {
        alpha *= sample_map_base(uint(cutout.z) - 1u, uv).a;
    }
    return alpha < cutout.x;
}

// The material at a surface point, its texture maps and vertex colour applied: k_d (and
// k_a, unless it has a map of its own) times the diffuse map, k_a times the ambient map,
// k_s times the specular map, k_e times the emission map; k_d and k_a times the vertex
// colour. uv and its derivatives dx, dy as for sample_map.
Material textured(Material m, vec2 uv, vec2 dx, vec2 dy, vec4 vertex_color) {
    vec3 kd = vec3(1.0);
    vec3 ka = vec3(1.0);
    vec3 ks = vec3(1.0);
    vec3 ke = vec3(1.0);
    // Each slot only where some material of the scene uses it: llvmpipe runs a sample's
    // fetches for every pixel whether or not its material has the map.
    if (scene_has(SCENE_DIFFUSE_MAPS)) {
        kd = m.maps.x > 0.0 ? sample_map(uint(m.maps.x) - 1u, uv, dx, dy).rgb : kd;
    }
    ka = kd;
    if (scene_has(SCENE_AMBIENT_MAPS)) {
        ka = m.maps.y > 0.0 ? sample_map(uint(m.maps.y) - 1u, uv, dx, dy).rgb : kd;
    }
    if (scene_has(SCENE_SPECULAR_MAPS)) {
        ks = m.maps.z > 0.0 ? sample_map(uint(m.maps.z) - 1u, uv, dx, dy).rgb : ks;
    }
    if (scene_has(SCENE_EMISSION_MAPS)) {
        ke = m.maps.w > 0.0 ? sample_map(uint(m.maps.w) - 1u, uv, dx, dy).rgb : ke;
    }
    m.diffuse.rgb *= kd * vertex_color.rgb;
    m.ambient.rgb *= ka * vertex_color.rgb;
    m.specular *= ks;
    m.emission.rgb *= ke;
    return m;
}

// A vertex's texture coordinates and linear colour (white where the mesh has none).
vec2 vertex_uv(uint index) {
    return scene_has(SCENE_UVS) ? texelFetch(vertex_uv_texels, int(index)).xy : vec2(0.0);
}

vec4 vertex_color(uint index) {
    uvec2 c = scene_has(SCENE_VERTEX_COLORS) ? texelFetch(vertex_color_texels, int(index)).xy : uvec2(~0u);
    return vec4(unpackUnorm2x16(c.x), unpackUnorm2x16(c.y));
}

#endif
