#version 450
// The pass for scenes with cut-outs: the alpha test of alpha_mask.glsl.
#include "sky_camera_frag.glsl"
