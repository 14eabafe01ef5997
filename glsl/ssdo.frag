#version 450
// DO pass writing the DO ratio alone: see ssdo.glsl.
#define WRITE_LDIR 0
#define WRITE_OCCLUDER_MASK 0
#include "ssdo.glsl"
