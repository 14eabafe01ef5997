#version 450
// Depth- and normal-aware upsample of one half-sized image: see upsample.glsl.
#define SOURCES 1
#include "upsample.glsl"
