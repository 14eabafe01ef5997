#version 450
// Geometry-aware blur of two buffers with shared weights: see blur.glsl.
#define SOURCES 2
#include "blur.glsl"
