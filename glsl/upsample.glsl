// The shaders compiled from this file, each with its #defines (build.rs):
// variant upsample.frag: SOURCES=1
// variant upsample2.frag: SOURCES=2

// Upsample pass (half_resolution): brings half-sized images (DO's ratio and L_ind, the
// shadow factors, SSAO) to full resolution by joint bilateral upsampling
// (common/bilateral.glsl), so that everything after them runs as at full resolution.
//
// SOURCES (1 or 2) is defined by the wrapper: upsample.frag, upsample2.frag.
#include "bilateral.glsl"

layout(set = 1, binding = 0) uniform sampler2D normals;
layout(set = 1, binding = 1) uniform sampler2D half_a;
layout(location = 0) out vec4 out_a;
#if SOURCES == 2
layout(set = 1, binding = 2) uniform sampler2D half_b;
layout(location = 1) out vec4 out_b;
#endif

void main() {
    UpsampleTaps taps = upsample_taps(normals, ivec2(gl_FragCoord.xy));
    out_a = upsampled(half_a, taps);
#if SOURCES == 2
    out_b = upsampled(half_b, taps);
#endif
}
