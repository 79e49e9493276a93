#version 460
// The segment queue: one invocation turns the two lists' lengths (segments.comp) into the
// indirect dispatches of the shading and background passes, SHADE_SEGMENTS segments a
// workgroup, in rows of DISPATCH_ROW workgroups.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = 1) in;

uvec3 dispatch_of(uint listed) {
    return dispatch_in_rows((listed + SHADE_SEGMENTS - 1u) / SHADE_SEGMENTS);
}

void main() {
    shade_dispatch = dispatch_of(hit_segments);
    background_dispatch = dispatch_of(miss_segments);
}
