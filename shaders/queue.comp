#version 460
// Pass 3, the raster queue: one invocation turns the number of jobs the large setup queued into the
// indirect dispatch of the tile path (rows of DISPATCH_ROW workgroups), or into none when
// the jobs did not fit (the host then grows the buffers and renders the frame again).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"

layout(local_size_x = 1) in;

void main() {
    dispatch = dispatch_in_rows(queue_fits() ? job_count : 0u);
}
