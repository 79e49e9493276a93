#version 460
// Pass 4, the tile path (see tiles_main.glsl), one invocation per column of a tile: for
// CPU devices, which run a workgroup eight invocations at a time and repeat a tile's loop
// step and test for each eight; with a column each, a tile has two such chunks, not 32.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_EXT_control_flow_attributes : require
#define TILE_PATH_ROWS TILE_SIZE
#include "tiles_main.glsl"
