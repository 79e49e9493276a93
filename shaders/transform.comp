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
    VertexPosition v = vertices[i];
    Object o = objects[v.object];
    precise vec4 world = transform_point(o.model, v.position);
    vec3 normal = mat3(o.normal_matrix) * vertex_normals[i].xyz;
    clip_positions[i] = transform_point(view.view_proj, world.xyz);
    world_positions[i] = vec4(world.xyz, 1.0);
    // A normal without direction (zero, or not finite) stays zero (docs/lighting-model.md).
    world_normals[i] = vec4(unit_or_zero(normal), 0.0);
}
