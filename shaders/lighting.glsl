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

// R_a + R_d + R_s of light L at point p with unit normal n, unit view vector v.
vec3 phong_light(Light L, Material m, vec3 p, vec3 n, vec3 v) {
    vec3 i = vec3(0.0);      // unit vector from p toward the light
    float scale = 1.0;       // falloff and spot factor: scale all three components
    if (L.kind == LIGHT_DIRECTIONAL) {
        i = -L.direction.xyz;
    } else if (L.kind == LIGHT_POINT || L.kind == LIGHT_SPOT) {
        vec3 to_light = L.position.xyz - p;
        float dist2 = dot(to_light, to_light);
        i = to_light * inversesqrt(dist2);
        // Beyond its range (docs/lighting-model.md) a light gives nothing.
        scale = L.range > 0.0 && dist2 > L.range * L.range ? 0.0 : 1.0 / dist2;
        if (L.kind == LIGHT_SPOT) {
            float cos_theta = dot(L.direction.xyz, -i);
            scale = cos_theta < L.cos_cutoff ? 0.0 : scale * spot_factor(cos_theta, L.exponent);
        }
    }

    vec3 result = m.ambient.rgb * L.ambient.rgb * scale;
    if (L.kind == LIGHT_AMBIENT) {
        return result;
    }
    float i_dot_n = dot(i, n);
    result += m.diffuse.rgb * L.diffuse.rgb * (scale * max(i_dot_n, 0.0));
    if (i_dot_n > 0.0) {
        vec3 r = 2.0 * i_dot_n * n - i;
        result += m.specular.rgb * L.specular.rgb * (scale * specular_factor(dot(r, v), m.specular.w));
    }
    return result;
}

#ifdef SUBGROUP_LIGHTS
// A light handed round the subgroup: invocation i holds word min(i, 5) of it (one gather
// for the subgroup) and shuffles give each word to every invocation: on llvmpipe six
// vpermd instead of a gather per field. Every invocation of the subgroup must be active,
// and the subgroup at least six wide.
Light shuffled_light(vec4 mine) {
    vec4 head = subgroupShuffle(mine, 0u);
    Light L;
    L.kind = floatBitsToUint(head.x);
    L.cos_cutoff = head.y;
    L.exponent = head.z;
    L.range = head.w;
    L.position = subgroupShuffle(mine, 1u);
    L.direction = subgroupShuffle(mine, 2u);
    L.ambient = subgroupShuffle(mine, 3u);
    L.diffuse = subgroupShuffle(mine, 4u);
    L.specular = subgroupShuffle(mine, 5u);
    return L;
}

// Light l of the light block.
Light block_light(uint l) {
    return shuffled_light(ubo_light_words[6u * l + min(gl_SubgroupInvocationID, 5u)]);
}

// Light l of the storage buffer.
Light storage_light(uint l) {
    return shuffled_light(light_words[6u * l + min(gl_SubgroupInvocationID, 5u)]);
}
#else
Light block_light(uint l) {
    return ubo_lights[l];
}

Light storage_light(uint l) {
    return lights[l];
}
#endif

// The reflected intensity R at point p with normal n (need not be unit length), summed
// over every light of the scene. Lighting is two-sided: a normal facing away from the eye
// is flipped first. `tile` is the screen tile whose light list (from the culling pass)
// holds every light that can reach p, or ALL_LIGHTS to consider them all.
vec3 shade_point(Material m, vec3 p, vec3 n, uint tile) {
    vec3 v = normalize(view.eye.xyz - p);
    n = normalize(n);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    vec3 color = vec3(0.0);
    // The same sum, from the uniform block when every light fits in it, else from the
    // storage buffer. Each loop's condition holds its case, so the loop not taken stops
    // after one pass (llvmpipe predicates control flow and leaves a loop only at its back
    // edge, once no lane is active: that pass still runs, with every lane masked off).
    // With more lights than the block holds, the tile's list when there is one: lights
    // left out of it give nothing at p (they are beyond their range), so the sum is the same.
    bool in_block = scene.light_count <= UBO_LIGHTS;
    uint listed = ALL_LIGHTS;
#ifdef STAGE_COMPUTE
    uint counted = tile_light_count[tile == ALL_LIGHTS ? 0u : tile];
    listed = in_block || tile == ALL_LIGHTS ? ALL_LIGHTS : counted;
#endif
    bool every = !in_block && listed == ALL_LIGHTS;
    for (uint l = 0u; in_block && l < scene.light_count; l++) {
        color += phong_light(block_light(l), m, p, n, v);
    }
    for (uint l = 0u; every && l < scene.light_count; l++) {
        color += phong_light(storage_light(l), m, p, n, v);
    }
#ifdef STAGE_COMPUTE
    for (uint i = 0u; !every && !in_block && i < listed; i++) {
        color += phong_light(storage_light(tile_lights[tile * TILE_LIGHTS + i]), m, p, n, v);
    }
#endif
    return color;
}

// The stored pixel value: round(255 * clamp(R, 0, 1)), no gamma, ties to even. One
// rounding of the product (floor(x + 0.5) would round twice: 0.7 * 255 = 178.49999 -> 179).
uvec3 quantize(vec3 c) {
    precise vec3 scaled = clamp(c, 0.0, 1.0) * 255.0;
    return uvec3(roundEven(scaled));
}

#endif
