#version 450
// The pass for scenes with cut-outs: the alpha test of alpha_mask.glsl.
#define MASKED
#include "wide_view_vert.glsl"
