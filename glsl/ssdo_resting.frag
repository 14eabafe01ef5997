#version 450
// DO pass writing the DO ratio alone and, for a resting view, its temporal blend (the
// temporal pass's outputs: history.glsl): see ssdo.glsl.
#define WRITE_LDIR 0
#define WRITE_OCCLUDER_MASK 0
#define RESTING_BLEND 1
#include "ssdo.glsl"
