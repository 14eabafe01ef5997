#version 450
// Geometry-aware blur of one buffer: see blur.glsl.
#define SOURCES 1
#include "blur.glsl"
