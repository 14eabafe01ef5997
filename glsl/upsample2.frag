#version 450
// Depth- and normal-aware upsample of two half-sized images with shared weights: see
// upsample.glsl.
#define SOURCES 2
#include "upsample.glsl"
