#version 450
#include "backface_vert.glsl"
