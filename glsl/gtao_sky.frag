#version 450
// GTAO pass with the sky cameras: see gtao.glsl.
#define GTAO_SKY 1
#include "gtao.glsl"
