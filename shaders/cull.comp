#version 460
// Pass 5, light culling (only for scenes with more lights than the uniform block holds):
// one invocation per 16×16 screen tile lists the lights that can reach what the tile
// shows. The visible points lie in the tile's frustum between the nearest and farthest
// depth the raster kept there; a point or spot light with a range is listed only if its
// sphere meets the world-space box around that slice. Point and spot lights without a
// range are always listed; directional lights are never (shading takes them all). A tile that shows nothing lists none; one reached by more lights than its list
// holds (tile_list_slots: at most TILE_LIGHTS) keeps ALL_LIGHTS, and shading then
// considers every light.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint tile = min(linear_index(), view.tile_total - 1u);
    bool real = linear_index() < view.tile_total;
    uvec2 t = uvec2(tile % view.tiles.x, tile / view.tiles.x);
    uvec2 first = t * TILE_SIZE;
    uvec2 last = min(first + TILE_SIZE, view.extent) - 1u;

    // The depth range of the tile's hits (256 reads, far below the loop limiter).
    float lo = 2.0;
    float hi = -1.0;
    for (uint y = first.y; y <= last.y; y++) {
        for (uint x = first.x; x <= last.x; x++) {
            uint64_t v = visibility[y * view.extent.x + x];
            bool hit = uint(v) != NO_TRIANGLE;
            float depth = uintBitsToFloat(uint(v >> 32));
            lo = hit ? min(lo, depth) : lo;
            hi = hit ? max(hi, depth) : hi;
        }
    }
    // Above CULL_MAX_LIGHTS the loop below would come near llvmpipe's loop limiter: list
    // nothing and let shading consider every light.
    bool too_many = scene.light_count > CULL_MAX_LIGHTS;
    bool empty = hi < lo;

    // The world-space box around the tile's frustum between those depths.
    vec3 box_lo = vec3(1e30);
    vec3 box_hi = vec3(-1e30);
    vec2 size = vec2(view.extent);
    for (uint k = 0u; k < 8u; k++) {
        vec2 s = vec2((k & 1u) != 0u ? last.x + 1u : first.x, (k & 2u) != 0u ? last.y + 1u : first.y);
        vec4 ndc = vec4(s.x / size.x * 2.0 - 1.0, 1.0 - s.y / size.y * 2.0, (k & 4u) != 0u ? hi : lo, 1.0);
        vec4 w = view.inv_view_proj * ndc;
        vec3 corner = w.xyz / w.w;
        box_lo = min(box_lo, corner);
        box_hi = max(box_hi, corner);
    }
    // A little margin for the rounding of the corners.
    vec3 margin = (box_hi - box_lo) * 1e-4 + 1e-4;
    box_lo -= margin;
    box_hi += margin;

    // Only point and spot lights can have a range (directional lights are always shaded):
    // the list holds the point lights that reach the tile, then the spot lights (the
    // lights are grouped by kind), and the count word both counts.
    uint slots = tile_list_slots();
    uint n = 0u;
    uint points = 0u;
    bool overflow = false;
    for (uint l = scene.point_first; !empty && !too_many && l < scene.spot_end; l++) {
        Light L = lights[l];
        vec3 d = max(max(box_lo - L.position.xyz, L.position.xyz - box_hi), vec3(0.0));
        bool reaches = L.range <= 0.0 || dot(d, d) <= L.range * L.range;
        if (reaches && n < slots && real) {
            tile_lights[tile * slots + n] = l;
        }
        overflow = overflow || (reaches && n >= slots);
        n += reaches ? 1u : 0u;
        points += reaches && l < scene.spot_first ? 1u : 0u;
    }
    if (real) {
        tile_light_count[tile] = too_many || overflow ? ALL_LIGHTS : (empty ? 0u : points | ((n - points) << 16));
    }
}
