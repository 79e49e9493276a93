#version 460
// The pipeline backend's fragment stage: the driver interpolates world position and
// normal (perspective-correct), then the same lighting code as the compute shading pass.
#include "common.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 normal;
layout(location = 2) flat in uint triangle;
layout(location = 3) flat in uint object;

layout(location = 0) out uvec4 out_color;
// Same layout as the compute visibility image; the coverage count is not known here.
layout(location = 1) out uvec4 out_visibility;

void main() {
    // Per-object back-face culling. frontFace is counter-clockwise, and the vertex stage's
    // y flip keeps what is counter-clockwise on screen counter-clockwise for Vulkan.
    if (!gl_FrontFacing && (objects[object].flags.x & OBJECT_CULL_BACK_FACES) != 0u) {
        discard;
    }
    vec3 c = shade_point(materials[tri_material[triangle]], world, normal, ALL_LIGHTS);
    out_color = uvec4(quantize(c), 255u);
    out_visibility = uvec4(floatBitsToUint(gl_FragCoord.z), triangle, 0u, 0u);
}
