#version 450
// Back-face pass: only the view-space position is needed downstream.
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;

layout(location = 0) out vec3 v_view_position;

void main() {
    vec4 p = frame.view * (draw.model * vec4(in_position, 1.0));
    v_view_position = p.xyz;
    gl_Position = frame.proj * p;
}
