#version 450
// DO pass without the bounce: see ssdo.glsl.
#define WRITE_OCCLUDER_MASK 0
#include "ssdo.glsl"
