#version 450
// Geometry-aware blur of one buffer, guided by its accumulated variance: see blur.glsl.
#define SOURCES 1
#define GUIDED 1
#include "blur.glsl"
