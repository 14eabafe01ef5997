#version 450
#include "wide_view_vert.glsl"
