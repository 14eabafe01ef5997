// Lighting pass (report 2.1 step 6): L_specular from the GGX microfacet model, the
// unoccluded (shadowed) diffuse term the accumulate pass scales by the DO ratio, and (when
// WRITE_PBR is 1: lighting.frag) the PBR colour L_pbr (diffuse + specular, no occlusion)
// for comparison; specular.frag writes L_specular alone.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "color.glsl"
#include "shading.glsl"
#include "shadow.glsl"
#include "bilateral.glsl"

// Half resolution: the shadow factors (binding 4) are half-sized, and upsampled here by
// depth and normal (common/bilateral.glsl) instead of in a pass of their own (the
// lighting pass is their only full-sized reader).
layout(constant_id = 17) const bool HALF_SHADOWS = false;

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
layout(set = 1, binding = 3) uniform sampler2D material;
layout(set = 1, binding = 4) uniform sampler2D shadow_factors;

layout(location = 0) out vec4 out_specular;
// The unoccluded Lambertian term, each light with its shadow factor: the accumulate pass
// scales it by the blurred DO ratio.
layout(location = 1) out vec4 out_diffuse;
#if WRITE_PBR
layout(location = 2) out vec4 out_pbr;
#endif
#if WRITE_SKY
// The sky's diffuse light alone, which the AO mode occludes; out_diffuse then holds the
// lights' diffuse terms only.
layout(location = 2) out vec4 out_sky;
#endif

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    vec2 uv = q.uv;
    float depth = q.depth;
    if (is_empty_depth(depth)) {
        vec3 sky = safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv))));
        out_specular = vec4(0.0);
        // The background is the sky itself: the diffuse term carries it to the frame.
        out_diffuse = vec4(sky, 1.0);
#if WRITE_PBR
        out_pbr = vec4(sky, 1.0);
#endif
#if WRITE_SKY
        out_sky = vec4(0.0, 0.0, 0.0, 1.0);
#endif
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
    // Each light's own shadow factor scales its specular and diffuse terms (equation 4
    // per light); L_pbr has no directional occlusion (the report's key 4 compares them).
    vec3 spec = sky_specular(s);
    vec3 sky_diffuse = s.rho / PI * sky_irradiance(to_world_dir(s.n));
#if WRITE_SKY
    vec3 diffuse = vec3(0.0);
    out_sky = vec4(safe_radiance(sky_diffuse), 1.0);
#else
    vec3 diffuse = sky_diffuse;
#endif
    vec4 shadows = HAS_SHADOWS && HALF_SHADOWS ? upsampled(shadow_factors, upsample_taps(normals, px))
                                               : shadow_factors_at(shadow_factors, px);
    for (int j = 0; j < LIGHT_SLOTS; ++j) {
        // An off light's terms are multiplied by 0 (a mask, not a branch).
        float lit = light_on(j) ? light_unshadowed(shadows, j) : 0.0;
        vec3 e;
        vec3 l = light_direction(j, s.p, e);
        spec += ggx_specular(s.n, s.v, l, s.f0, s.alpha) * e * lit;
        diffuse += s.rho / PI * e * (max(dot(s.n, l), 0.0) * lit);
    }
    out_specular = vec4(safe_radiance(spec), 1.0);
    out_diffuse = vec4(safe_radiance(diffuse), 1.0);
#if WRITE_PBR
    out_pbr = vec4(safe_radiance(diffuse + spec), 1.0);
#endif
}
