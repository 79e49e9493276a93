#version 460
// Pass 1, vertex transform: one invocation per vertex writes its clip-space position,
// world position and unit world normal (or zero).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "surface.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint i = linear_index();
    if (i >= scene.vertex_count) {
        return;
    }
    // A normal without direction (zero, or not finite) stays zero (docs/lighting-model.md).
    vec3 world;
    vec3 normal;
    vertex_world(i, world, normal);
    clip_positions[i] = transform_point(view.view_proj, world);
    world_positions[i] = vec4(world, 1.0);
    world_normals[i] = vec4(normal, 0.0);
}
