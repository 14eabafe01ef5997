#version 450
#include "shadow_map_frag.glsl"
