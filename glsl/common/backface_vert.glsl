// The shaders compiled from this file, each with its #defines (build.rs):
// variant backface.vert:
// variant backface_masked.vert: MASKED

// Back-face pass: only the view-space position is needed downstream.
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;

layout(location = 0) out vec3 v_view_position;

#ifdef MASKED
// The cut-out's texture coordinates (alpha_mask.glsl).
layout(location = 2) in vec2 in_uv;
layout(location = 7) out vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    v_uv = in_uv;
#endif
    vec4 p = frame.view * (draw.model * vec4(in_position, 1.0));
    v_view_position = p.xyz;
    gl_Position = frame.proj * p;
}
