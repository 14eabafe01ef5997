#version 450
// Lighting pass of the AO mode: L_specular, the lights' diffuse terms, and the sky's
// diffuse light apart (the term AO occludes): see lighting.glsl.
#define WRITE_PBR 0
#define WRITE_SKY 1
#include "lighting.glsl"
