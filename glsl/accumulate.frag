#version 450
// Accumulate pass (report 2.1 step 12).
// SSDO, equation 4: fColor = L_ind + clamp(1 - shadow, 0, 1) * (L_dir + L_specular).
//   Shadows are per light and already inside L_specular and the diffuse term (equation
//   4 per light); L_dir is the blurred DO ratio times the unoccluded diffuse term, so
//   that the blur smooths the occlusion and its noise but not the lighting.
// SSAO, equation 1: fColor = (1 - occlusion) * colorResponse, with L_pbr as the response.
#include "frame.glsl"
#include "color.glsl"
#include "bilateral.glsl"

// 0: SSDO, 1: SSAO, 2: SSDO with DO off (the report's key 4: L_pbr for L_dir + L_spec),
// 3: AO, the fair baseline: the lights' diffuse terms (shadowed) + L_specular +
//    (1 - occlusion) * the sky's diffuse light.
layout(constant_id = 2) const int MODE = 0;
// SSDO with the bounce: binding 3 holds L_ind.
layout(constant_id = 4) const bool HAS_INDIRECT = false;
// Half resolution: the DO ratio or occlusion (binding 0) and L_ind (binding 3) are
// half-sized, and upsampled here by depth and normal (common/bilateral.glsl) instead of
// in a pass of their own.
layout(constant_id = 13) const bool HALF_RATIO = false;
layout(constant_id = 14) const bool HALF_INDIRECT = false;

// SSDO: 0 = DO ratio, 1 = unoccluded diffuse, 2 = L_specular, 3 = L_ind.
// SSAO: 0 = occlusion, 1 = L_pbr. AO: 0 = occlusion, 1 = the lights' diffuse terms,
// 2 = L_specular, 3 = the sky's diffuse light. Unused bindings hold stand-ins, never read.
layout(set = 1, binding = 0) uniform sampler2D ratio_or_occlusion;
layout(set = 1, binding = 1) uniform sampler2D diffuse_or_pbr;
layout(set = 1, binding = 2) uniform sampler2D specular;
layout(set = 1, binding = 3) uniform sampler2D indirect;
layout(set = 1, binding = 4) uniform sampler2D normals;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    UpsampleTaps taps;
    if (HALF_RATIO || HALF_INDIRECT) taps = upsample_taps(normals, px);
    vec4 ratio = HALF_RATIO ? upsampled(ratio_or_occlusion, taps) : texelFetch(ratio_or_occlusion, px, 0);
    vec3 color;
    if (MODE == 1) {
        float occlusion = ratio.r;
        color = clamp(1.0 - occlusion, 0.0, 1.0) * texelFetch(diffuse_or_pbr, px, 0).rgb;
    } else if (MODE == 3) {
        float occlusion = ratio.r;
        color = texelFetch(diffuse_or_pbr, px, 0).rgb + texelFetch(specular, px, 0).rgb
            + clamp(1.0 - occlusion, 0.0, 1.0) * texelFetch(indirect, px, 0).rgb;
    } else {
        vec3 diffuse = texelFetch(diffuse_or_pbr, px, 0).rgb;
        if (MODE == 0) diffuse *= ratio.rgb;
        color = diffuse + texelFetch(specular, px, 0).rgb;
        if (HAS_INDIRECT) color += (HALF_INDIRECT ? upsampled(indirect, taps) : texelFetch(indirect, px, 0)).rgb;
    }
    out_color = vec4(safe_radiance(color), 1.0);
}
