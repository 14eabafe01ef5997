// DO pass (report 2.1 step 4): direct radiance L_dir by equation 2,
//   L_dir(P) = sum_i rho/pi * L_in(w_i) * V(w_i) * cos(theta_i) * delta_omega,
// and plain directional-occlusion visibility (the mean of V) for the debug views.
//
// L_in is the sky, filtered over each sample's solid angle, plus the point lights. For
// a point light the report weights each sample by the absorb coefficient
// max(0, w_i . l) (2.2.4); here those weights are normalised so that an unoccluded
// surface receives exactly I cos(theta_l) / d^2, the light's physical irradiance, and
// occlusion removes the fraction of the lobe around l that is blocked. With shadow maps,
// each light's term is also scaled by its own shadow factor (equation 4 per light).
#include "frame.glsl"
#include "color.glsl"
#include "sky.glsl"
#include "lights.glsl"
#include "tangent.glsl"
#include "occlusion.glsl"
#include "shadow.glsl"

// The wrappers ssdo.frag and ssdo_bounce.frag define WRITE_OCCLUDER_MASK to 0 or 1.

// Inputs, set 1 (SsdoPass in src/render/passes/ssdo.rs binds them in this order).
layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
layout(set = 1, binding = 3) uniform sampler2D backface_depth;
layout(set = 1, binding = 4) uniform sampler2DArray sample_directions;
layout(set = 1, binding = 5) uniform sampler2D shadow_factors;

layout(location = 0) out vec4 out_ldir; // rgb: L_dir, a: visibility
#if WRITE_OCCLUDER_MASK
// Bit i of the 64-bit mask: sample i found an occluder. The bounce pass reads it instead
// of repeating the occluder test (the report's second deficiency).
layout(location = 1) out uvec2 out_occluders;
#endif

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec2 uv = pixel_uv(px);
    float depth = texelFetch(view_depth, px, 0).r;
    if (is_empty_depth(depth)) {
        // Background: the sky as seen through the pixel, fully visible.
        out_ldir = vec4(safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv)))), 1.0);
#if WRITE_OCCLUDER_MASK
        out_occluders = uvec2(0u);
#endif
        return;
    }
    vec3 rho = texelFetch(albedo, px, 0).rgb;
    vec3 n = texelFetch(normals, px, 0).xyz;
    vec3 p = view_position(uv, depth);
    mat3 frame_n = tangent_frame(n);
    ivec2 tile_px = px % int(frame.sampling.z);
    int count = int(frame.sampling.y);
    int light_count = frame.counts.z;
    float radius = frame.sampling.x;

    vec3 to_light[MAX_LIGHTS];
    vec3 light_e[MAX_LIGHTS];
    float lobe_all[MAX_LIGHTS];
    float lobe_visible[MAX_LIGHTS];
    for (int j = 0; j < light_count; ++j) {
        to_light[j] = light_direction(j, p, light_e[j]);
        lobe_all[j] = 0.0;
        lobe_visible[j] = 0.0;
    }

    vec3 sky_sum = vec3(0.0);
    float visible = 0.0;
    uvec2 occluders = uvec2(0u);
    for (int i = 0; i < count; ++i) {
        vec4 s = texelFetch(sample_directions, ivec3(tile_px, i), 0);
        vec3 offset = frame_n * s.xyz;           // lambda_i * w_i in view space
        // s.w = lambda_i >= 0.05 (MIN_STEP in samples.rs): the division is safe.
        vec3 w = offset / s.w;
        float cos_theta = max(s.z / s.w, 0.0);
        ivec2 hit;
        float v = sample_occluded(view_depth, backface_depth, p + offset * radius, hit) ? 0.0 : 1.0;
        visible += v;
        if (v == 0.0 && i < 64) {
            if (i < 32) occluders.x |= 1u << uint(i);
            else occluders.y |= 1u << uint(i - 32);
        }
        sky_sum += sky_radiance_sample(to_world_dir(w)) * (v * cos_theta);
        for (int j = 0; j < light_count; ++j) {
            float a = max(dot(w, to_light[j]), 0.0) * cos_theta;
            lobe_all[j] += a;
            lobe_visible[j] += a * v;
        }
    }
    float visibility = visible / float(count);
    vec3 irradiance = sky_sum * frame.sampling.w;
    for (int j = 0; j < light_count; ++j) {
        float cos_l = max(dot(n, to_light[j]), 0.0);
        // With few samples no direction may fall inside the light's lobe; the plain
        // visibility then stands in for the lobe's.
        float lobe_v = lobe_all[j] > 1e-6 ? lobe_visible[j] / lobe_all[j] : visibility;
        irradiance += light_e[j] * (cos_l * lobe_v * light_unshadowed(shadow_factors, px, j));
    }
    out_ldir = vec4(safe_radiance(rho / PI * irradiance), safe_unit(visibility));
#if WRITE_OCCLUDER_MASK
    out_occluders = occluders;
#endif
}
