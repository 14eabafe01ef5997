#version 450
// DO pass that also records which samples found occluders, for the bounce pass: see ssdo.glsl.
#define WRITE_OCCLUDER_MASK 1
#include "ssdo.glsl"
