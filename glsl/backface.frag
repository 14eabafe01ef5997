#version 450
#include "backface_frag.glsl"
