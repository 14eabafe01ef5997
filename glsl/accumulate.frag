#version 450
// Accumulate pass (report 2.1 step 12).
// SSDO, equation 4: fColor = L_ind + clamp(1 - shadow, 0, 1) * (L_dir + L_specular).
//   Shadows are per light and already inside L_specular and the diffuse term (equation
//   4 per light); L_dir is the blurred DO ratio times the unoccluded diffuse term, so
//   that the blur smooths the occlusion and its noise but not the lighting.
// SSAO, equation 1: fColor = (1 - occlusion) * colorResponse, with L_pbr as the response.
#include "direct.glsl"
#include "bilateral.glsl"

// 0: SSDO, 1: SSAO, 2: SSDO with DO off (the report's key 4: L_pbr for L_dir + L_spec),
// 3: AO, the fair baseline: the lights' diffuse terms (shadowed) + L_specular +
//    (1 - occlusion) * the sky's diffuse light.
// 5: SSDO's visibility as scalar AO (the ablation of DO's directional part): as 3, with
//    the DO ratio's alpha, the mean visibility of the same taps, for the occlusion, and
//    L_ind added. Always SHADED.
// 4: GTAO, as engines light a sky with it: the same, with the sky's diffuse light at the
//    bent normal b (binding 0's xyz) times the visibility V (its w): rho/pi E_sky(b) V.
layout(constant_id = 2) const int MODE = 0;
// SSDO with the bounce: binding 3 holds L_ind.
layout(constant_id = 4) const bool HAS_INDIRECT = false;
// Half resolution: the DO ratio or occlusion (binding 0) and L_ind (binding 3) are
// half-sized, and upsampled here by depth and normal (common/bilateral.glsl) instead of
// in a pass of their own.
layout(constant_id = 13) const bool HALF_RATIO = false;
layout(constant_id = 14) const bool HALF_INDIRECT = false;
// The pass shades the pixel itself (common/direct.glsl: the lighting pass's terms, from
// the G-buffer at bindings 5-7 and the shadow factors at 8, half-sized with
// HALF_SHADOWS) instead of reading the lighting pass's images at bindings 1 and 2 (and
// 3 in AO mode): where nothing else reads them and no resting view keeps them, one
// pass and two or three full-sized images fewer, and one set of upsample taps for the
// shadows, the ratio and L_ind.
layout(constant_id = 20) const bool SHADED = false;
layout(constant_id = 17) const bool HALF_SHADOWS = false;
// GTAO: the multi-bounce fit of Jimenez et al. 2016 (albedo at binding 6).
layout(constant_id = 24) const bool MULTIBOUNCE = false;

// SSDO: 0 = DO ratio, 1 = unoccluded diffuse, 2 = L_specular, 3 = L_ind.
// SSAO: 0 = occlusion, 1 = L_pbr. AO: 0 = occlusion, 1 = the lights' diffuse terms,
// 2 = L_specular, 3 = the sky's diffuse light. SHADED: 5 = view depth, 6 = albedo,
// 7 = material, 8 = shadow factors. Unused bindings hold stand-ins, never read.
layout(set = 1, binding = 0) uniform sampler2D ratio_or_occlusion;
layout(set = 1, binding = 1) uniform sampler2D diffuse_or_pbr;
layout(set = 1, binding = 2) uniform sampler2D specular;
layout(set = 1, binding = 3) uniform sampler2D indirect;
layout(set = 1, binding = 4) uniform sampler2D normals;
layout(set = 1, binding = 5) uniform sampler2D view_depth;
layout(set = 1, binding = 6) uniform sampler2D albedo;
layout(set = 1, binding = 7) uniform sampler2D material;
layout(set = 1, binding = 8) uniform sampler2D shadow_factors;

layout(location = 0) out vec4 out_color;

// The lighting pass's terms at px (its images, or shaded here): the diffuse term (for
// SSAO, L_pbr), L_specular, and in AO mode the sky's diffuse light.
DirectTerms lit_terms(ivec2 px, UpsampleTaps taps) {
    DirectTerms t;
    if (!SHADED) {
        t.diffuse = texelFetch(diffuse_or_pbr, px, 0).rgb;
        t.specular = MODE == 1 ? vec3(0.0) : texelFetch(specular, px, 0).rgb;
        t.sky = (MODE == 3 || MODE == 4) ? texelFetch(indirect, px, 0).rgb : vec3(0.0);
        return t;
    }
    Pixel q = current_pixel(view_depth);
    if (is_empty_depth(q.depth)) {
        // As the lighting pass: the background's sky in the diffuse term (the ratio and
        // the occlusion are 1 and 0 there).
        t.diffuse = background_radiance(q.uv);
        t.specular = vec3(0.0);
        t.sky = vec3(0.0);
        return t;
    }
    Surface s = gbuffer_surface(q, normals, albedo, material);
    if (MODE == 1) {
        // L_pbr, as pbr.frag: unshadowed, no occlusion.
        t.diffuse = safe_radiance(unoccluded_diffuse(s) + specular_radiance(s));
        t.specular = vec3(0.0);
        t.sky = vec3(0.0);
        return t;
    }
    vec4 shadows = HAS_SHADOWS && HALF_SHADOWS ? upsampled(shadow_factors, taps) : shadow_factors_at(shadow_factors, px);
    return direct_terms(s, shadows, MODE >= 3);
}

// GTAO's multi-bounce fit (Jimenez et al. 2016, their cubic in V per albedo channel): the
// light the occluders reflect, for occluders of the surface's own albedo.
vec3 multibounce(float v, vec3 rho) {
    vec3 a = 2.0404 * rho - 0.3324;
    vec3 b = -4.7951 * rho + 0.6417;
    vec3 c = 2.7552 * rho + 0.6903;
    return max(vec3(v), ((v * a + b) * v + c) * v);
}

// The sky's diffuse light of the pixel at the bent normal b: the lighting's term at the
// normal n, rho/pi E(n), rescaled by E(b)/E(n) (the SH9 irradiance, world space). Where
// E(n) vanishes so does the term, and the rescaled one stays at most rho/pi E(b).
vec3 sky_at_bent_normal(vec3 sky_at_n, vec3 n, vec3 b) {
    vec3 e_n = sky_irradiance(to_world_dir(n));
    vec3 e_b = sky_irradiance(to_world_dir(b));
    return sky_at_n * e_b / max(e_n, vec3(1e-6));
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    UpsampleTaps taps;
    if (HALF_RATIO || HALF_INDIRECT || (SHADED && HAS_SHADOWS && HALF_SHADOWS)) taps = upsample_taps(normals, px);
    DirectTerms lit = lit_terms(px, taps);
    vec4 ratio = HALF_RATIO ? upsampled(ratio_or_occlusion, taps) : texelFetch(ratio_or_occlusion, px, 0);
    vec3 color;
    if (MODE == 1) {
        float occlusion = ratio.r;
        color = clamp(1.0 - occlusion, 0.0, 1.0) * lit.diffuse;
    } else if (MODE == 3) {
        float occlusion = ratio.r;
        color = lit.diffuse + lit.specular + clamp(1.0 - occlusion, 0.0, 1.0) * lit.sky;
    } else if (MODE == 5) {
        float visibility = clamp(ratio.a, 0.0, 1.0);
        color = lit.diffuse + lit.specular + visibility * lit.sky;
        if (HAS_INDIRECT) color += (HALF_INDIRECT ? upsampled(indirect, taps) : texelFetch(indirect, px, 0)).rgb;
    } else if (MODE == 4) {
        // The blur and the upsample average visibilities and bent normals: V clamped to
        // [0, 1] only now (a slice alone can exceed 1), b renormalised.
        float v = clamp(ratio.w, 0.0, 1.0);
        vec3 n = texelFetch(normals, px, 0).xyz;
        vec3 b = dot(ratio.xyz, ratio.xyz) > 1e-8 ? normalize(ratio.xyz) : n;
        vec3 sky = sky_at_bent_normal(lit.sky, n, b);
        vec3 occlusion = MULTIBOUNCE ? multibounce(v, texelFetch(albedo, px, 0).rgb) : vec3(v);
        color = lit.diffuse + lit.specular + occlusion * sky;
    } else {
        vec3 diffuse = lit.diffuse;
        if (MODE == 0) diffuse *= ratio.rgb;
        color = diffuse + lit.specular;
        if (HAS_INDIRECT) color += (HALF_INDIRECT ? upsampled(indirect, taps) : texelFetch(indirect, px, 0)).rgb;
    }
    out_color = vec4(safe_radiance(color), 1.0);
}
