// GGX microfacet specular (Walter et al. 2007) with Smith height-correlated visibility
// and Schlick's Fresnel.
#ifndef BRDF_GLSL
#define BRDF_GLSL
#include "frame.glsl"

// GGX normal distribution D(h) for roughness alpha.
float ggx_distribution(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    // d >= a2 > 0 for alpha >= 0.02 (the material clamp), so no division by zero.
    return a2 / (PI * d * d);
}

// Smith height-correlated visibility V = G / (4 n.l n.v).
float smith_visibility(float n_dot_v, float n_dot_l, float alpha) {
    float a2 = alpha * alpha;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    // Both terms vanish only at grazing light and view together; the floor keeps 0/0 out.
    return 0.5 / max(gv + gl, 1e-7);
}

vec3 fresnel_schlick(vec3 f0, float v_dot_h) {
    float f = pow(1.0 - clamp(v_dot_h, 0.0, 1.0), 5.0);
    return f0 + (1.0 - f0) * f;
}

// A material with F0 = 0 (no MTL Ks) has no specular layer at all; Schlick's formula
// would otherwise still reflect at grazing angles.
bool has_specular(vec3 f0) { return max(f0.r, max(f0.g, f0.b)) > 0.0; }

// The specular BRDF times cos(theta_l): radiance out per unit irradiance-normal in.
vec3 ggx_specular(vec3 n, vec3 v, vec3 l, vec3 f0, float alpha) {
    if (!has_specular(f0)) return vec3(0.0);
    float n_dot_l = dot(n, l);
    float n_dot_v = dot(n, v);
    if (n_dot_l <= 0.0 || n_dot_v <= 0.0) return vec3(0.0);
    vec3 h = normalize(l + v);
    float n_dot_h = max(dot(n, h), 0.0);
    return ggx_distribution(n_dot_h, alpha) * smith_visibility(n_dot_v, n_dot_l, alpha)
        * fresnel_schlick(f0, dot(v, h)) * n_dot_l;
}

// Directional albedo of the specular lobe under uniform light, split-sum style
// (Karis 2014's analytic fit): scales a prefiltered environment lookup.
vec3 ggx_environment_scale(vec3 f0, float n_dot_v, float alpha) {
    const vec4 c0 = vec4(-1.0, -0.0275, -0.572, 0.022);
    const vec4 c1 = vec4(1.0, 0.0425, 1.04, -0.04);
    float roughness = sqrt(alpha);
    vec4 r = roughness * c0 + c1;
    float a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
    vec2 ab = vec2(-1.04, 1.04) * a004 + r.zw;
    return f0 * ab.x + ab.y;
}

#endif
