#version 450
#include "sky_camera_vert.glsl"
