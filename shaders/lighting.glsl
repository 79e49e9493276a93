// The Phong reflection model of docs/lighting-model.md, for one light at one surface point.
// Shared by every shader that lights a pixel, so backends differ only in rasterization.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

// cos^e(theta) for the spot profile, with max(cos, 0) behind the axis and 0^0 = 1.
float spot_factor(float cos_theta, float e) {
    if (e == 0.0) {
        return 1.0;
    }
    float c = max(cos_theta, 0.0);
    return c > 0.0 ? pow(c, e) : 0.0;
}

// max(r.v, 0)^alpha, where alpha = 0 gives 1 (the caller has already checked i.n > 0).
float specular_factor(float r_dot_v, float alpha) {
    if (alpha == 0.0) {
        return 1.0;
    }
    float c = max(r_dot_v, 0.0);
    return c > 0.0 ? pow(c, alpha) : 0.0;
}

// Which form the specular term takes (src/backend/compute/passes/shade.rs specializes it per
// scene; the graphics pipeline reads the scene's flag).
layout(constant_id = SPEC_REFLECTION) const uint SHADE_REFLECTION = REFLECTION_RUNTIME;

bool blinn_phong() {
    return SHADE_REFLECTION == REFLECTION_BLINN_PHONG ||
           (SHADE_REFLECTION == REFLECTION_RUNTIME && (scene.flags & SCENE_BLINN_PHONG) != 0u);
}

// Whether the shading code looks up shadow maps, and the view's detail maps too
// (SHADOWS_OWN, SHADOWS_DETAIL: src/backend/compute/passes/shade.rs specializes it per
// scene and view; the graphics pipeline has none).
layout(constant_id = SPEC_SHADOWS) const uint SHADE_SHADOWS = 0u;

// The most the depth tolerance grows by for a plane's slope, in texels of the map: the
// slope of a plane at 63° to the light. More lets light leak past occluders that touch a
// surface the light grazes, such as Sponza's ledges and jambs (docs/experiments.md,
// "Shadow tolerance on Sponza").
const float MAX_SHADOW_SLOPE = 2.0;

// The cube face that x's direction from a point light at `light` falls on (its largest
// component; ties go to x, then y), as src/gpu/shadow.rs (cube_face) chooses.
uint cube_face_of(vec3 light, vec3 x) {
    vec3 d = x - light;
    vec3 a = abs(d);
    return a.x >= a.y && a.x >= a.z ? (d.x >= 0.0 ? 0u : 1u)
         : a.y >= a.z               ? (d.y >= 0.0 ? 2u : 3u)
                                    : (d.z >= 0.0 ? 4u : 5u);
}

// d, a direction from a point light, in the axes of cube face `face`'s view: (right, up,
// forward), as src/gpu/shadow.rs (CUBE_FACES) looks along each face's axis. The faces'
// views differ only in these axes, so a lookup needs no face's matrix.
vec3 cube_face_axes(uint face, vec3 d) {
    return face == 0u ? vec3(-d.z, -d.y, d.x)
         : face == 1u ? vec3(d.z, -d.y, -d.x)
         : face == 2u ? vec3(d.x, d.z, d.y)
         : face == 3u ? vec3(d.x, -d.z, -d.y)
         : face == 4u ? vec3(d.x, -d.y, d.z)
                      : vec3(-d.x, -d.y, -d.z);
}

// A map's view from its seven texels (src/gpu/shadow.rs; the matrix's columns, then near,
// far, texel size and bias, then size, first texel, orthographic and detail, then the
// cascade splits, which only a light's first map holds).
ShadowLayer unpack_shadow_layer(uvec4 c0, uvec4 c1, uvec4 c2, uvec4 c3, uvec4 a, uvec4 b, uvec4 c) {
    ShadowLayer s;
    s.view_proj = mat4(uintBitsToFloat(c0), uintBitsToFloat(c1), uintBitsToFloat(c2), uintBitsToFloat(c3));
    s.near = uintBitsToFloat(a.x);
    s.far = uintBitsToFloat(a.y);
    s.texel_size = uintBitsToFloat(a.z);
    s.depth_bias = uintBitsToFloat(a.w);
    s.size = b.x;
    s.first_texel = b.y;
    s.orthographic = b.z;
    s.detail = b.w;
    s.cascade_splits = uintBitsToFloat(c.xy);
    s.pad0 = 0u;
    s.pad1 = 0u;
    return s;
}

// Map i's view, read as texels (a gather each on llvmpipe, where a struct read from a
// storage buffer at a per-pixel index is a masked load per lane and word): six of them,
// and the seventh, the cascade splits, only with `splits`.
ShadowLayer shadow_layer(uint i, bool splits) {
    int t = 7 * int(i);
    return unpack_shadow_layer(texelFetch(shadow_layer_texels, t), texelFetch(shadow_layer_texels, t + 1),
                               texelFetch(shadow_layer_texels, t + 2), texelFetch(shadow_layer_texels, t + 3),
                               texelFetch(shadow_layer_texels, t + 4), texelFetch(shadow_layer_texels, t + 5),
                               splits ? texelFetch(shadow_layer_texels, t + 6) : uvec4(0u));
}

// Point x's clip position in light L's own map f (its first): the map's matrix for a
// single map; for a cube, in `face` (the one x falls on), from the face's axes (the faces
// share the first one's size, texel size and bias). A cube face's clip z is left at 0:
// its distance is clip w, and nothing tests its depth range.
vec4 own_clip(ShadowLayer f, bool cube, uint face, vec3 light, vec3 x) {
    if (cube) {   // the same for every lookup of the light
        // A face is size texels across, 2 tan(half) at distance 1 (tan(half) = 1 + 4 / size,
        // widened_half_angle), and its clip x and y are the axes' over tan(half).
        float cot = 2.0 / (f.texel_size * float(f.size));
        vec3 e = cube_face_axes(face, x - light);
        return vec4(cot * e.x, cot * e.y, 0.0, e.z);
    }
    return f.view_proj * vec4(x, 1.0);
}

// Whether a lookup may use map s for a point whose clip position in it is `clip`: a map
// in use (size > 0) that holds the point in depth, and across at least
// SHADOW_DETAIL_MARGIN texels inside its edge, as src/gpu/shadow.rs (holds) decides.
bool shadow_holds(ShadowLayer s, vec4 clip) {
    float edge = (1.0 - 2.0 * float(SHADOW_DETAIL_MARGIN) / float(max(s.size, 1u))) * clip.w;
    return s.size != 0u && clip.w > 0.0 && abs(clip.x) <= edge && abs(clip.y) <= edge && clip.z >= 0.0 &&
           clip.z <= clip.w;
}

// 1 where texel t of map s does not occlude a point at distance `reach` (already less the
// bias), else 0.
float shadow_tap(ShadowLayer s, ivec2 t, float reach) {
    return texelFetch(shadow_texels, int(s.first_texel + uint(t.y) * s.size + uint(t.x))).x >= reach ? 1.0 : 0.0;
}

// The fraction of light L's shadow-map taps that see point p (1: lit, 0: in shadow), for a
// point with unit shading normal n, unit normal g of its triangle's face the eye sees and
// unit direction i toward the light (docs/lighting-model.md, "Shadows"); f is the light's
// first map (first_shadow_map). 1 for a light without shadows.
float shadow_visibility(Light L, ShadowLayer f, vec3 p, vec3 n, vec3 g, vec3 i) {
    if (SHADE_SHADOWS == 0u || L.shadow_count == 0u) {
        return 1.0;
    }
    // The map: the light's detail map for the slice of the view's depth p falls in, where
    // it holds p, else its own map (the cube face p falls on), as src/gpu/shadow.rs
    // (ShadowPlan::layer_at) chooses. The light's first map names, for this view, its
    // first detail map (1 + its index; 0: none) and the depths where the second and third
    // slices begin. Only a detail map's view is read here: a cube's faces differ from the
    // first only in their axes.
    bool cube = L.shadow_count == 6u;
    ShadowLayer s = f;
    vec4 p_clip = own_clip(f, cube, cube_face_of(L.position.xyz, p), L.position.xyz, p);
    bool detailed = false;
    // (A pipeline for a view without detail maps compiles none of this: SHADOWS_OWN.)
    if (SHADE_SHADOWS == SHADOWS_DETAIL && f.detail != 0u) {
        vec2 splits = f.cascade_splits;
        float depth = dot(p - view.eye.xyz, view.ray_forward.xyz);
        uint slot = f.detail - 1u + (depth >= splits.x ? 1u : 0u) + (depth >= splits.y ? 1u : 0u);
        ShadowLayer d = shadow_layer(slot, false);
        vec4 d_clip = d.view_proj * vec4(p, 1.0);
        if (shadow_holds(d, d_clip)) {
            s = d;
            detailed = true;
            p_clip = d_clip;
        }
    }
    bool ortho = s.orthographic != 0u;
    // The bias: depth_bias texels of the map at p, in world units.
    float texel = ortho ? s.texel_size : p_clip.w * s.texel_size;
    float bias = s.depth_bias * texel;
    // Looked up from p moved off the surface, along its normal toward the light, by the bias.
    vec3 side = dot(n, i) >= 0.0 ? n : -n;
    vec3 q = p + side * bias;
    // q stays in the detail map that holds p unless a large bias takes it out; near a
    // cube's seam it may fall on the next face. Either way it is looked up where it lies.
    vec4 clip = s.view_proj * vec4(q, 1.0);
    if (!detailed || !shadow_holds(s, clip)) {
        uint face = cube ? cube_face_of(L.position.xyz, q) : 0u;
        s = f;
        s.first_texel += face * f.size * f.size;
        ortho = s.orthographic != 0u;
        clip = own_clip(f, cube, face, L.position.xyz, q);
    }
    float distance = ortho ? s.near + clip.z * (s.far - s.near) : clip.w;
    // A tap occludes q when nearer the light than q by more than the bias plus what p's
    // plane itself needs: across the up to 1.5 texels a side between q and a tap's centre
    // the plane's distance changes by up to 1.5 √2 t tan ψ (ψ its angle to i), less how far
    // q's offset already put it before the plane along the light's ray, b (side · g) / cos ψ.
    // Where the shading normal is the plane's and b is 1.5 texels, that is nothing up to
    // ψ = 45°; at most it is MAX_SHADOW_SLOPE texels (grazing light, or a smoothed normal
    // turned far from its face). Where the light is behind the face the eye sees
    // (g · i ≤ 0), the face is in the way, as the cpu backend's ray from q finds: the bias
    // alone.
    float cos_g = dot(g, i);
    float tan_g = sqrt(max(1.0 - cos_g * cos_g, 0.0)) / max(cos_g, 1e-6);
    float ahead = bias * dot(side, g) / max(cos_g, 1e-6);
    float slope = cos_g > 0.0 ? clamp(2.1213203 * texel * tan_g - ahead, 0.0, MAX_SHADOW_SLOPE * texel) : 0.0;
    float reach = distance - bias - slope;
    // The texel q falls in, as the raster lays out the map (row 0 at the top).
    vec2 ndc = clip.xy / clip.w;
    float size = float(s.size);
    ivec2 centre = ivec2(floor(vec2((ndc.x * 0.5 + 0.5) * size, (0.5 - ndc.y * 0.5) * size)));
    // Percentage-closer filtering: the share of the 3 × 3 texels around it that do not
    // occlude q (taps beyond the map's edge read its edge). Written out, not looped: a
    // loop here would run once per tap and light, and llvmpipe ends every loop of an
    // invocation after 65 535 iterations in all.
    ivec2 last = ivec2(int(s.size) - 1);
    float lit = shadow_tap(s, clamp(centre + ivec2(-1, -1), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(0, -1), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(1, -1), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(-1, 0), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre, ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(1, 0), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(-1, 1), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(0, 1), ivec2(0), last), reach) +
                shadow_tap(s, clamp(centre + ivec2(1, 1), ivec2(0), last), reach);
    return lit / 9.0;
}

// R_a + R_d + R_s of light L at point p with unit normal n and unit view vector v, given
// the unit vector i from the point toward the light and the factor (falloff and spot
// profile) that scales all three components. The specular cosine is r · v (Phong, r the
// mirror direction of i) or n · h (Blinn–Phong, h the unit halfway vector of i and v; 0
// where i = −v and there is no halfway direction). Where the light casts shadows, its
// diffuse and specular parts are scaled by the share of it that reaches p (g: the unit
// normal of p's triangle's face the eye sees, for the lookup's tolerance; f: the light's
// first shadow map).
vec3 phong_terms(Light L, ShadowLayer f, Material m, vec3 p, vec3 n, vec3 g, vec3 v, vec3 i, float scale) {
    vec3 result = m.ambient.rgb * L.ambient * scale;
    float i_dot_n = dot(i, n);
    if (SHADE_SHADOWS != 0u && i_dot_n > 0.0 && scale > 0.0) {
        scale *= shadow_visibility(L, f, p, n, g, i);
    }
    result += m.diffuse.rgb * L.diffuse * (scale * max(i_dot_n, 0.0));
    if (i_dot_n > 0.0) {
        float cosine;
        if (blinn_phong()) {
            vec3 h = i + v;
            float h2 = dot(h, h);
            cosine = h2 > 0.0 ? dot(n, h) * inversesqrt(h2) : 0.0;
        } else {
            vec3 r = 2.0 * i_dot_n * n - i;
            cosine = dot(r, v);
        }
        result += m.specular * L.specular.rgb * (scale * specular_factor(cosine, m.shininess));
    }
    return result;
}

// One function per kind of light, so that each kind's loop holds only its own code.
// (Ambient lights are summed on the host: their whole part is k_a times the sum.)
vec3 directional_light(Light L, ShadowLayer f, Material m, vec3 p, vec3 n, vec3 g, vec3 v) {
    return phong_terms(L, f, m, p, n, g, v, -L.direction.xyz, 1.0);
}

// The unit direction i from p toward a point light, and its falloff, 0 beyond its range
// (docs/lighting-model.md).
float point_falloff(Light L, vec3 p, out vec3 i) {
    vec3 to_light = L.position.xyz - p;
    float dist2 = dot(to_light, to_light);
    i = to_light * inversesqrt(dist2);
    return L.range > 0.0 && dist2 > L.range * L.range ? 0.0 : 1.0 / dist2;
}

vec3 point_light(Light L, ShadowLayer f, Material m, vec3 p, vec3 n, vec3 g, vec3 v) {
    vec3 i;
    float scale = point_falloff(L, p, i);
    return phong_terms(L, f, m, p, n, g, v, i, scale);
}

vec3 spot_light(Light L, ShadowLayer f, Material m, vec3 p, vec3 n, vec3 g, vec3 v) {
    vec3 i;
    float scale = point_falloff(L, p, i);
    float cos_theta = dot(L.direction.xyz, -i);
    scale = cos_theta < L.cos_cutoff ? 0.0 : scale * spot_factor(cos_theta, L.exponent);
    // The smooth cone (KHR_lights_punctual): ((cos θ − cos θ_max) / (cos θ_inner − cos θ_max))²,
    // clamped to [0, 1]; direction.w holds the denominator's reciprocal, 0 for a hard cone.
    float cone = clamp((cos_theta - L.cos_cutoff) * L.direction.w, 0.0, 1.0);
    scale *= L.direction.w > 0.0 ? cone * cone : 1.0;
    return phong_terms(L, f, m, p, n, g, v, i, scale);
}

#ifdef SUBGROUP_LIGHTS
// A light handed round the subgroup: invocation i holds word min(i, LIGHT_WORDS - 1) of
// it (one gather for the subgroup) and shuffles give each word to every invocation: on
// llvmpipe six vpermd instead of a gather per field. Every invocation of the subgroup must
// be active, and the subgroup at least LIGHT_WORDS wide. The words are Light's members in
// its order, four 32-bit members to a word (the layout test of src/gpu/structs.rs holds
// Light to those offsets).
Light shuffled_light(vec4 mine) {
    vec4 head = subgroupShuffle(mine, 0u);
    Light L;
    L.kind = floatBitsToUint(head.x);
    L.cos_cutoff = head.y;
    L.exponent = head.z;
    L.range = head.w;
    L.position = subgroupShuffle(mine, 1u);
    L.direction = subgroupShuffle(mine, 2u);
    vec4 ambient = subgroupShuffle(mine, 3u);
    L.ambient = ambient.xyz;
    L.shadow_first = floatBitsToUint(ambient.w);
    vec4 diffuse = subgroupShuffle(mine, 4u);
    L.diffuse = diffuse.xyz;
    L.shadow_count = floatBitsToUint(diffuse.w);
    L.specular = subgroupShuffle(mine, 5u);
    return L;
}

// Light L's first shadow map (its only one, or its cube's first face), with the splits of
// its detail maps, handed round like a light: invocation i reads texel min(i, 6) of the
// map's seven, and shuffles give each to every invocation (one gather for the subgroup,
// instead of one per texel). The subgroup must be at least seven wide.
ShadowLayer shuffled_first_shadow_map(Light L) {
    uvec4 mine = texelFetch(shadow_layer_texels, 7 * int(L.shadow_first) + int(min(gl_SubgroupInvocationID, 6u)));
    return unpack_shadow_layer(subgroupShuffle(mine, 0u), subgroupShuffle(mine, 1u), subgroupShuffle(mine, 2u),
                               subgroupShuffle(mine, 3u), subgroupShuffle(mine, 4u), subgroupShuffle(mine, 5u),
                               subgroupShuffle(mine, 6u));
}

// Light l of the light block.
Light block_light(uint l) {
    return shuffled_light(ubo_light_words[LIGHT_WORDS * l + min(gl_SubgroupInvocationID, LIGHT_WORDS - 1u)]);
}

// Light l of the storage buffer.
Light storage_light(uint l) {
    return shuffled_light(light_words[LIGHT_WORDS * l + min(gl_SubgroupInvocationID, LIGHT_WORDS - 1u)]);
}
#else
Light block_light(uint l) {
    return ubo_lights[l];
}

Light storage_light(uint l) {
    return lights[l];
}
#endif

// Light L's first shadow map, as shadow_visibility takes it: read once a light, where the
// whole subgroup takes part, rather than once a lookup (the first map's view serves every
// lookup but a detail map's). Nothing is read for a light without shadows (L is the same
// for the whole subgroup), or where no light casts any.
ShadowLayer first_shadow_map(Light L) {
    if (SHADE_SHADOWS == 0u || L.shadow_count == 0u) {
        return unpack_shadow_layer(uvec4(0u), uvec4(0u), uvec4(0u), uvec4(0u), uvec4(0u), uvec4(0u), uvec4(0u));
    }
#ifdef SUBGROUP_LIGHTS
    return shuffled_first_shadow_map(L);
#else
    return shadow_layer(L.shadow_first, SHADE_SHADOWS == SHADOWS_DETAIL);
#endif
}

// What the shading code was specialized for (src/backend/compute/passes/shade.rs): the kinds of
// light the scene has (KIND_* bits), and where its lights are read from (SOURCE_*). The
// defaults suit any scene. A kind left out drops its loop from the shader altogether.
layout(constant_id = SPEC_LIGHT_KINDS) const uint SHADE_LIGHT_KINDS = KINDS_ALL;
layout(constant_id = SPEC_LIGHT_SOURCE) const uint SHADE_LIGHT_SOURCE = SOURCE_RUNTIME;

// Light l of the scene, from the uniform block or from the storage buffer.
Light scene_light(uint l, bool block) {
    if (block) {
        return block_light(l);
    }
    return storage_light(l);
}

// The light at position i of a tile's list (starting at `base`), or light i itself when
// there is no list.
uint listed_light(uint i, bool listed, uint base) {
#ifdef STAGE_COMPUTE
    return listed ? tile_lights[base + i] : i;
#else
    return i;
#endif
}

// The reflected intensity R at point p with normal n (need not be unit length), summed
// over every light of the scene. n is already on the lit side (surface.glsl,
// shading_normal: lighting is two-sided); g is the unit normal of the face of p's triangle
// that the eye sees (any unit vector where no light casts shadows). `tile` is the screen tile whose light list (from the culling pass)
// holds every point and spot light that can reach p, or ALL_LIGHTS to consider them all.
vec3 shade_point(Material m, vec3 p, vec3 n, vec3 g, uint tile) {
    vec3 v = toward_viewer(p);
    n = normalize(n);
    vec3 color = m.ambient.rgb * scene.ambient.rgb;
    // Every light fits in the uniform block, or they are read from the storage buffer.
    bool block = SHADE_LIGHT_SOURCE == SOURCE_BLOCK ||
                 (SHADE_LIGHT_SOURCE == SOURCE_RUNTIME && scene.light_count <= UBO_LIGHTS);
    if ((SHADE_LIGHT_KINDS & KIND_DIRECTIONAL) != 0u) {
        for (uint l = scene.directional_first; l < scene.point_first; l++) {
            Light L = scene_light(l, block);
            color += directional_light(L, first_shadow_map(L), m, p, n, g, v);
        }
    }
    // Point and spot lights: all of them, or the tile's list when culling made one
    // (lights left out of it are beyond their range at p, so the sum is the same).
    uvec2 points = uvec2(scene.point_first, scene.spot_first);
    uvec2 spots = uvec2(scene.spot_first, scene.spot_end);
    bool listed = false;
    uint base = 0u;
#ifdef STAGE_COMPUTE
    if (!block && tile != ALL_LIGHTS) {
        uint counted = tile_light_count[tile];
        listed = counted != ALL_LIGHTS;
        uint point_count = counted & 0xFFFFu;
        points = listed ? uvec2(0u, point_count) : points;
        spots = listed ? uvec2(point_count, point_count + (counted >> 16)) : spots;
        base = tile * tile_list_slots();
    }
#endif
    if ((SHADE_LIGHT_KINDS & KIND_POINT) != 0u) {
        for (uint i = points.x; i < points.y; i++) {
            Light L = scene_light(listed_light(i, listed, base), block);
            color += point_light(L, first_shadow_map(L), m, p, n, g, v);
        }
    }
    if ((SHADE_LIGHT_KINDS & KIND_SPOT) != 0u) {
        for (uint i = spots.x; i < spots.y; i++) {
            Light L = scene_light(listed_light(i, listed, base), block);
            color += spot_light(L, first_shadow_map(L), m, p, n, g, v);
        }
    }
    return color;
}

// The sRGB transfer curve (IEC 61966-2-1) of a linear value in [0, 1].
vec3 srgb_encode(vec3 c) {
    return mix(1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, 12.92 * c, lessThanEqual(c, vec3(0.0031308)));
}

// The stored pixel value: round(255 * clamp(R, 0, 1)), no gamma unless the view asks for
// the sRGB curve (applied to the clamped value), ties to even. One rounding of the product
// (floor(x + 0.5) would round twice: 0.7 * 255 = 178.49999 -> 179).
// A NaN channel (possible only as 0 · ∞, a light exactly at the surface) is stored as 0.
uvec3 quantize(vec3 c) {
    c = clamp(mix(c, vec3(0.0), isnan(c)), 0.0, 1.0);
    if ((view.flags & VIEW_SRGB) != 0u) {
        c = srgb_encode(c);
    }
    precise vec3 scaled = c * 255.0;
    return uvec3(roundEven(scaled));
}

// Eye depth: distance from the eye along the camera's viewing direction (clip w for a
// perspective camera; for an orthographic one, whose w is 1, from the eye's plane).
float eye_depth(vec3 p) {
    return (view.flags & VIEW_ORTHOGRAPHIC) != 0u ? dot(p - view.eye.xyz, view.ray_forward.xyz)
                                                   : (view.view_proj * vec4(p, 1.0)).w;
}

// A unit normal as the surface output stores it: its octahedral map (the unit octahedron
// |x| + |y| + |z| = 1 unfolded onto the square [-1, 1]², the lower half folded over the
// corners), two snorm16 in a word. Decoded on the host (`gpu::frame::unpack_normal`), it is
// within 1e-4 of n in every component.
uint pack_normal(vec3 n) {
    vec2 p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
    if (n.z < 0.0) {
        p = (1.0 - abs(p.yx)) * vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
    }
    return packSnorm2x16(p);
}

#endif
