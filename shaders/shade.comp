#version 460
// Pass 6, shading (see shade_main.glsl), reading each light directly (from the light block
// or the storage buffer): for devices whose subgroups cannot shuffle, or hold fewer than
// six invocations.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "shade_main.glsl"
