#version 450
// Lighting pass (report 2.1 step 6): L_specular from the GGX microfacet model, and the
// PBR colour L_pbr (diffuse + specular, no occlusion) for comparison.
#include "frame.glsl"
#include "color.glsl"
#include "shading.glsl"
#include "shadow.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
layout(set = 1, binding = 3) uniform sampler2D material;
layout(set = 1, binding = 4) uniform sampler2D shadow_factors;

layout(location = 0) out vec4 out_specular;
layout(location = 1) out vec4 out_pbr;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec2 uv = pixel_uv(px);
    float depth = texelFetch(view_depth, px, 0).r;
    if (is_empty_depth(depth)) {
        out_specular = vec4(0.0);
        out_pbr = vec4(safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv)))), 1.0);
        return;
    }
    vec4 m = texelFetch(material, px, 0);
    Surface s;
    s.p = view_position(uv, depth);
    s.n = texelFetch(normals, px, 0).xyz;
    s.v = -normalize(s.p);
    s.rho = texelFetch(albedo, px, 0).rgb;
    s.f0 = m.rgb;
    // The material stores roughness in [0.02, 1]; 8-bit storage can round below.
    s.alpha = max(m.a, 0.02);
    // L_specular carries each light's own shadow (equation 4 per light); L_pbr has none.
    vec3 spec_sky = sky_specular(s);
    vec3 spec_shadowed = spec_sky;
    vec3 spec_open = spec_sky;
    for (int j = 0; j < frame.counts.z; ++j) {
        vec3 lj = light_specular(s, j);
        spec_open += lj;
        spec_shadowed += lj * light_unshadowed(shadow_factors, px, j);
    }
    out_specular = vec4(safe_radiance(spec_shadowed), 1.0);
    out_pbr = vec4(safe_radiance(unoccluded_diffuse(s) + spec_open), 1.0);
}
