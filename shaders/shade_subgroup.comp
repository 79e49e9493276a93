#version 460
// Pass 6, shading (see shade_main.glsl), with each light (of the light block or the storage
// buffer) read once per subgroup and handed to every invocation by shuffles (lighting.glsl, SUBGROUP_LIGHTS).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#define SUBGROUP_LIGHTS 1
#include "shade_main.glsl"
