#version 460
// Pass 2a, the large setup's queue: one invocation turns the number of triangles setup
// listed for the large setup into that pass's indirect dispatch (rows of DISPATCH_ROW
// workgroups of LINEAR_WG).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = 1) in;

void main() {
    large_dispatch = dispatch_in_rows((large_count + LINEAR_WG - 1u) / LINEAR_WG);
}
