#version 450
// Geometry-aware blur of two buffers with shared weights, guided by the first one's
// accumulated variance: see blur.glsl.
#define SOURCES 2
#define GUIDED 1
#include "blur.glsl"
