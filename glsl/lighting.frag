#version 450
// Lighting pass writing L_specular and L_pbr: see lighting.glsl.
#define WRITE_PBR 1
#define WRITE_SKY 0
#include "lighting.glsl"
