#version 460
// Pass 4, the tile path (see tiles_main.glsl), one invocation per pixel of a tile: for
// GPUs, whose many lanes want many invocations.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_EXT_control_flow_attributes : require
#define TILE_PATH_ROWS 1u
#include "tiles_main.glsl"
