#version 450
// DO pass writing the DO ratio, L_dir and the occluder mask for the bounce: see ssdo.glsl.
#define WRITE_LDIR 1
#define WRITE_OCCLUDER_MASK 1
#include "ssdo.glsl"
