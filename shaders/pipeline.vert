#version 460
// The pipeline backend's vertex stage: the compute transform pass's arithmetic, one
// invocation per triangle corner. Draws are not indexed; the vertex pulls its index, so
// gl_VertexIndex / 3 is the triangle id (no geometry-shader feature needed for it).
// The triangle's first corner also classifies the triangle for the degenerate-triangle
// rule of surface.glsl and hands the fragment stage its normal (flat), zero if degenerate.
#include "common.glsl"
#include "surface.glsl"
#include "texture.glsl"

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) flat out uint out_triangle;
layout(location = 3) flat out uint out_object;
// The triangle's normal (B − A) × (C − A), or zero for a degenerate triangle.
layout(location = 4) flat out vec3 out_triangle_normal;
layout(location = 5) out vec2 out_uv;
layout(location = 6) out vec4 out_color;

void main() {
    uint triangle = uint(gl_VertexIndex) / 3u;
    vertex_world(indices[gl_VertexIndex], out_world, out_normal);
    // Flat outputs come from the provoking vertex, the triangle's first (Vulkan's
    // default): only it fetches the other two corners.
    out_triangle_normal = vec3(0.0);
    if (gl_VertexIndex % 3u == 0u) {
        vec3 b, c, unused;
        vertex_world(indices[3u * triangle + 1u], b, unused);
        vertex_world(indices[3u * triangle + 2u], c, unused);
        vec3 N = cross(b - out_world, c - out_world);
        out_triangle_normal = degenerate(out_world, b, c, N) ? vec3(0.0) : N;
    }
    precise vec4 clip = transform_point(view.view_proj, out_world);
    out_uv = vertex_uv(indices[gl_VertexIndex]);
    out_color = vertex_color(indices[gl_VertexIndex]);
    out_triangle = triangle;
    out_object = vertices[indices[gl_VertexIndex]].object;
    // tilelight's NDC has +Y up; Vulkan's framebuffer y grows downward.
    gl_Position = vec4(clip.x, -clip.y, clip.z, clip.w);
}
