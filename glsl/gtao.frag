#version 450
// GTAO pass without the sky cameras: see gtao.glsl.
#define GTAO_SKY 0
#include "gtao.glsl"
