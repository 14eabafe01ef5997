#version 450
// Lighting pass writing L_specular alone: see lighting.glsl.
#define WRITE_PBR 0
#define WRITE_SKY 0
#include "lighting.glsl"
