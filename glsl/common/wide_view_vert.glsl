// The shaders compiled from this file, each with its #defines (build.rs):
// variant wide_view.vert:
// variant wide_view_masked.vert: MASKED

// Wide-view pass (the additional camera): the scene from the eye through a frustum
// whose tan(fov/2) is frame.wide_tan_half_fov; only the linear view depth is kept.
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;

layout(location = 0) out float v_view_depth;

#ifdef MASKED
// The cut-out's texture coordinates (alpha_mask.glsl).
layout(location = 2) in vec2 in_uv;
layout(location = 7) out vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    v_uv = in_uv;
#endif
    vec4 p = frame.view * draw.model * vec4(in_position, 1.0);
    v_view_depth = -p.z;
    vec4 clip = frame.proj * p;
    // The rendered frame's projection is symmetric: the wider one divides x and y by the
    // ratio of the tangents (wide_tan_half_fov >= 1.5 tan_half_fov when this pass runs).
    clip.xy *= frame.tan_half_fov / frame.wide_tan_half_fov;
    gl_Position = clip;
}
