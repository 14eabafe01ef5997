#version 450
#include "shadow_map_vert.glsl"
