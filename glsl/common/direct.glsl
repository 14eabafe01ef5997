// The direct terms of a G-buffer pixel: GGX specular of the lights and the sky, the
// Lambertian term, each light scaled by its own shadow factor (equation 4 per light).
// Shared by the lighting pass (lighting.glsl), which writes them, and the accumulate
// pass when it shades the pixel itself (accumulate.frag, SHADED).
#ifndef DIRECT_GLSL
#define DIRECT_GLSL
#include "frame.glsl"
#include "gbuffer.glsl"
#include "color.glsl"
#include "shading.glsl"
#include "shadow.glsl"

struct DirectTerms {
    vec3 specular;
    // The Lambertian term: the lights' (shadowed) and, unless `sky_apart`, the sky's.
    vec3 diffuse;
    // With `sky_apart` (the AO mode), the sky's diffuse light alone; else 0.
    vec3 sky;
};

// The surface of pixel q from the G-buffer.
Surface gbuffer_surface(Pixel q, sampler2D normals, sampler2D albedo, sampler2D material) {
    vec4 m = texelFetch(material, q.px, 0);
    Surface s;
    s.p = view_position(q.uv, q.depth);
    s.n = texelFetch(normals, q.px, 0).xyz;
    s.v = -normalize(s.p);
    s.rho = texelFetch(albedo, q.px, 0).rgb;
    s.f0 = m.rgb;
    // The material stores roughness in [0.02, 1]; 8-bit storage can round below.
    s.alpha = max(m.a, 0.02);
    return s;
}

// The direct terms of surface s, the shadow factors of its pixel `shadows`
// (shadow_factors_at, or upsampled). Each term is safe_radiance'd.
DirectTerms direct_terms(Surface s, vec4 shadows, bool sky_apart) {
    vec3 spec = sky_specular(s);
    vec3 sky_diffuse = s.rho / PI * sky_irradiance(to_world_dir(s.n));
    vec3 diffuse = sky_apart ? vec3(0.0) : sky_diffuse;
    for (int j = 0; j < LIGHT_SLOTS; ++j) {
        // An off light's terms are multiplied by 0 (a mask, not a branch).
        float lit = light_on(j) ? light_unshadowed(shadows, j) : 0.0;
        vec3 e;
        vec3 l = light_direction(j, s.p, e);
        spec += ggx_specular(s.n, s.v, l, s.f0, s.alpha) * e * lit;
        diffuse += s.rho / PI * e * (max(dot(s.n, l), 0.0) * lit);
    }
    DirectTerms t;
    t.specular = safe_radiance(spec);
    t.diffuse = safe_radiance(diffuse);
    t.sky = sky_apart ? safe_radiance(sky_diffuse) : vec3(0.0);
    return t;
}

// The sky seen through a background pixel at uv.
vec3 background_radiance(vec2 uv) {
    return safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv))));
}

#endif
