#version 450
// DO pass writing the DO ratio and L_dir: see ssdo.glsl.
#define WRITE_LDIR 1
#define WRITE_OCCLUDER_MASK 0
#include "ssdo.glsl"
