// The shaders compiled from this file, each with its #defines (build.rs):
// variant lighting.frag: WRITE_PBR=1 WRITE_SKY=0
// variant lighting_ao.frag: WRITE_PBR=0 WRITE_SKY=1
// variant specular.frag: WRITE_PBR=0 WRITE_SKY=0

// Lighting pass (report 2.1 step 6): L_specular from the GGX microfacet model, the
// unoccluded (shadowed) diffuse term the accumulate pass scales by the DO ratio, and (when
// WRITE_PBR is 1: lighting.frag) the PBR colour L_pbr (diffuse + specular, no occlusion)
// for comparison; specular.frag writes L_specular alone.
#include "direct.glsl"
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
    if (is_empty_depth(q.depth)) {
        vec3 sky = background_radiance(q.uv);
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
    Surface s = gbuffer_surface(q, normals, albedo, material);
    // Each light's own shadow factor scales its specular and diffuse terms (equation 4
    // per light); L_pbr has no directional occlusion (the report's key 4 compares them).
    vec4 shadows = HAS_SHADOWS && HALF_SHADOWS ? upsampled(shadow_factors, upsample_taps(normals, px))
                                               : shadow_factors_at(shadow_factors, px);
    DirectTerms t = direct_terms(s, shadows, WRITE_SKY == 1);
#if WRITE_SKY
    out_sky = vec4(t.sky, 1.0);
#endif
    out_specular = vec4(t.specular, 1.0);
    out_diffuse = vec4(t.diffuse, 1.0);
#if WRITE_PBR
    out_pbr = vec4(safe_radiance(t.diffuse + t.specular), 1.0);
#endif
}
