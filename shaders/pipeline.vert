#version 460
// The pipeline backend's vertex stage: the compute transform pass's arithmetic, one
// invocation per triangle corner. Draws are not indexed; the vertex pulls its index, so
// gl_VertexIndex / 3 is the triangle id (no geometry-shader feature needed for it).
#include "common.glsl"
#include "surface.glsl"

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) flat out uint out_triangle;
layout(location = 3) flat out uint out_object;

void main() {
    uint index = indices[gl_VertexIndex];
    VertexPosition v = vertices[index];
    Object o = objects[v.object];
    precise vec4 world = transform_point(o.model, v.position);
    precise vec4 clip = transform_point(view.view_proj, world.xyz);
    out_world = world.xyz;
    out_normal = unit_or_zero(mat3(o.normal_matrix) * vertex_normals[index].xyz);
    out_triangle = uint(gl_VertexIndex) / 3u;
    out_object = v.object;
    // tilelight's NDC has +Y up; Vulkan's framebuffer y grows downward.
    gl_Position = vec4(clip.x, -clip.y, clip.z, clip.w);
}
