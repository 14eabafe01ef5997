// The shaders compiled from this file, each with its #defines (build.rs):
// variant wide_view.frag:
// variant wide_view_masked.frag: MASKED

// Wide-view pass (src/render/passes/wide_view.rs): with neither culling nor a depth
// test, MIN blending keeps the nearest front face's depth in r and the nearest back
// face's in b (the depth pyramid's channels); each fragment writes `far` to the others.
#include "frame.glsl"

layout(location = 0) in float v_view_depth;

layout(location = 0) out vec4 out_depths;

#ifdef MASKED
#include "alpha_mask.glsl"
layout(location = 7) in vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    alpha_test(v_uv);
#endif
    float far = frame.camera_far;
    // Clamped below `far`: a fragment at or beyond it is "no surface" (is_empty_depth).
    float d = min(v_view_depth, far);
    out_depths = gl_FrontFacing ? vec4(d, far, far, far) : vec4(far, far, d, far);
}
