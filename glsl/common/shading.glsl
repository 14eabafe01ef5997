// Local shading terms shared by the lighting pass and the PBR reference.
#ifndef SHADING_GLSL
#define SHADING_GLSL
#include "frame.glsl"
#include "sky.glsl"
#include "lights.glsl"
#include "brdf.glsl"

struct Surface {
    vec3 p;      // view-space position
    vec3 n;      // view-space unit normal
    vec3 v;      // unit direction to the eye
    vec3 rho;    // albedo
    vec3 f0;     // specular reflectance at normal incidence
    float alpha; // GGX roughness
};

// GGX specular of light j.
vec3 light_specular(Surface s, int j) {
    vec3 e;
    vec3 l = light_direction(j, s.p, e);
    return ggx_specular(s.n, s.v, l, s.f0, s.alpha) * e;
}

// The sky's prefiltered GGX reflection.
vec3 sky_specular(Surface s) {
    if (!has_specular(s.f0)) return vec3(0.0);
    float n_dot_v = max(dot(s.n, s.v), 1e-4);
    vec3 r = to_world_dir(reflect(-s.v, s.n));
    // Rougher lobes read coarser mips of the map: alpha 1 reads the 1x1 mean.
    float lod = SKY_IS_MAP ? sqrt(s.alpha) * float(textureQueryLevels(sky_map) - 1) : 0.0;
    return sky_radiance_lod(r, lod) * ggx_environment_scale(s.f0, n_dot_v, s.alpha);
}

// GGX specular from every light plus the sky, unshadowed.
vec3 specular_radiance(Surface s) {
    vec3 sum = sky_specular(s);
    if (!has_specular(s.f0)) return sum;
    for (int j = 0; j < frame.light_count; ++j) sum += light_specular(s, j);
    return sum;
}

// Lambertian radiance from every light and the whole sky, with no occlusion.
vec3 unoccluded_diffuse(Surface s) {
    vec3 e_sum = sky_irradiance(to_world_dir(s.n));
    for (int j = 0; j < frame.light_count; ++j) {
        vec3 e;
        vec3 l = light_direction(j, s.p, e);
        e_sum += e * max(dot(s.n, l), 0.0);
    }
    return s.rho / PI * e_sum;
}

#endif
