// The shaders compiled from this file, each with its #defines (build.rs):
// variant sky_camera_masked.frag:

// Sky cameras' fragment stage: only where the scene has cut-outs (the opaque pass has
// none, depth alone); the depth is the rasterised one.
#include "frame.glsl"
#include "alpha_mask.glsl"
layout(location = 7) in vec2 v_uv;

void main() {
    alpha_test(v_uv);
}
