// The shaders compiled from this file, each with its #defines (build.rs):
// variant backface.frag:
// variant backface_masked.frag: MASKED

// Back-face depth pass (report 2.1 step 2): with front faces culled, the nearest back
// face's linear depth, for depth peeling (fig. 5).

layout(location = 0) in vec3 v_view_position;

layout(location = 0) out float out_backface_depth;

#ifdef MASKED
#include "alpha_mask.glsl"
layout(location = 7) in vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    alpha_test(v_uv);
#endif
    out_backface_depth = -v_view_position.z;
}
