#version 460
// Pass 1, vertex transform: one invocation per vertex writes its clip-space position,
// world position and unit world normal.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = LINEAR_WG) in;

void main() {
    uint i = linear_index();
    if (i >= scene.vertex_count) {
        return;
    }
    Vertex v = vertices[i];
    Object o = objects[v.object];
    precise vec4 world = transform_point(o.model, v.position);
    vec3 normal = mat3(o.normal_matrix) * v.normal;
    xformed[i].clip = transform_point(view.view_proj, world.xyz);
    xformed[i].world = vec4(world.xyz, 1.0);
    xformed[i].normal = vec4(normalize(normal), 0.0);
}
