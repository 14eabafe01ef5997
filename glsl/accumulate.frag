#version 450
// Accumulate pass (report 2.1 step 12).
// SSDO, equation 4: fColor = L_ind + clamp(1 - shadow, 0, 1) * (L_dir + L_specular).
//   Shadows are per light and already inside L_dir and L_specular (see the shadow
//   passes), so here the sum is L_ind + L_dir + L_specular.
// SSAO, equation 1: fColor = (1 - occlusion) * colorResponse, with L_pbr as the response.
#include "frame.glsl"
#include "color.glsl"

// 0: SSDO (binding 0 = L_dir, 1 = L_specular), 1: SSAO (0 = occlusion, 1 = L_pbr),
// 2: SSDO with DO off (key 4; binding 0 = L_pbr, which holds the specular already).
layout(constant_id = 2) const int MODE = 0;
// SSDO with the bounce: binding 2 holds L_ind.
layout(constant_id = 4) const bool HAS_INDIRECT = false;

layout(set = 1, binding = 0) uniform sampler2D direct_or_occlusion;
layout(set = 1, binding = 1) uniform sampler2D specular_or_pbr;
layout(set = 1, binding = 2) uniform sampler2D indirect;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec3 color;
    if (MODE == 1) {
        float occlusion = texelFetch(direct_or_occlusion, px, 0).r;
        color = clamp(1.0 - occlusion, 0.0, 1.0) * texelFetch(specular_or_pbr, px, 0).rgb;
    } else if (MODE == 2) {
        color = texelFetch(direct_or_occlusion, px, 0).rgb;
        if (HAS_INDIRECT) color += texelFetch(indirect, px, 0).rgb;
    } else {
        color = texelFetch(direct_or_occlusion, px, 0).rgb + texelFetch(specular_or_pbr, px, 0).rgb;
        if (HAS_INDIRECT) color += texelFetch(indirect, px, 0).rgb;
    }
    out_color = vec4(safe_radiance(color), 1.0);
}
