#version 450
// Shadow result pass (report 2.1 step 10, 2.2.5, 1.2.4): per shadow-casting light, the
// depth comparison against its cube shadow map with a slope-scaled bias
//   bias = max(bias_min, patchSize * 0.5 * tan(alpha)),
// at a point moved off the surface along its normal by a texel-sized normal offset,
// and the DO correction of Peter Panning: K samples between P and P + b*l are tested
// with the DO occluder test; if any is an occluder, P is in shadow.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "occlusion.glsl"
#include "shadow.glsl"

layout(constant_id = 5) const bool SHADOW_CORRECTION = true;
// The shadow slot this variant computes: ShadowPass builds one pipeline per slot, each
// writing its own channel. (One shader looping over the slots ran into a lavapipe 22.3
// defect: it recompiled it every frame and leaked ~1.4 MB each time, found by the soak
// test.)
layout(constant_id = 6) const int SLOT = 0;

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D backface_depth;
layout(set = 1, binding = 3) uniform sampler2DArray shadow_maps;

layout(location = 0) out vec4 out_shadow; // channel SLOT (the write mask keeps the others): 1 = in shadow

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    float depth = q.depth;
    vec4 result = vec4(0.0);
    if (is_empty_depth(depth)) {
        out_shadow = result;
        return;
    }
    vec3 p_view = view_position(q.uv, depth);
    vec3 p = (frame.inv_view * vec4(p_view, 1.0)).xyz;
    vec3 n = to_world_dir(texelFetch(normals, px, 0).xyz);
    float range = frame.shadow_range;
    float face_size = frame.shadow_face_size;
    const int k = SLOT;
    vec3 to_light = frame.shadow_light[k].xyz - p;
    float dist = length(to_light);
    // A light exactly at P lights it fully; no direction to test.
    if (dist <= 0.0) { out_shadow = result; return; }
    vec3 l = to_light / dist;
    float cos_a = dot(n, l);
    // Facing away from the light: its direct term is zero already (cos <= 0), so no
    // shadow is needed; marking it unshadowed keeps the blur from spreading a
    // shadow onto lit neighbours across the terminator.
    if (cos_a <= 0.0) { out_shadow = result; return; }
    float sin_a = sqrt(max(1.0 - cos_a * cos_a, 0.0));
    // The report's slope bias (2.2.5): tan(alpha) grows without bound at grazing light;
    // beyond 10 (84 degrees) the bias would push shadows off entirely, so it is capped
    // there, which is why it alone cannot hold at grazing incidence.
    float tan_a = min(sin_a / cos_a, 10.0);
    // Normal offset: the lookup point moves off the surface along n by a multiple of
    // the world size of one shadow-map texel at the receiver (2 dist / face_size bounds
    // it anywhere on a 90-degree face) times sin(alpha). On a planar receiver the map
    // stores the distance where a texel's centre ray meets the plane; it differs from
    // the distance where the ray through P' meets it by at most sin(alpha) times their
    // separation on the plane (the distance to the light is convex along the plane, with
    // gradient sin(alpha)), i.e. by at most 0.71 texel * sin(alpha) / cos(alpha), while
    // P' lies offset / cos(alpha) in front of the plane along its ray. An offset of at
    // least 0.71 texel * sin(alpha) therefore leaves no acne at any angle; the default
    // 1.5 keeps a factor of two for curved receivers and the normal's half precision.
    float texel_world = 2.0 * dist / face_size;
    vec3 p_lookup = p + n * (frame.shadow_normal_offset * texel_world * sin_a);
    vec3 to_light_lookup = frame.shadow_light[k].xyz - p_lookup;
    float dist_lookup = length(to_light_lookup);
    float d = dist_lookup / range;
    // patchSize is the size of one shadow-map texel in the map's depth units: a
    // 90-degree face spans 2 d over face_size texels.
    float patch_size = 2.0 * d / face_size;
    float bias = max(frame.shadow_bias_min, patch_size * 0.5 * tan_a * frame.shadow_slope_scale);
    // A light within the offset of the surface could put P' on it: the floor keeps the
    // direction finite (any face then serves; such a light lights P fully anyway).
    l = to_light_lookup / max(dist_lookup, 1e-30);
    int face = cube_face(-l);
    vec4 clip = frame.shadow_view_proj[k * 6 + face] * vec4(p_lookup, 1.0);
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    // texelFetch: nearest texel, no sampler state (the map holds distances, not
    // colours to filter).
    ivec2 texel = clamp(ivec2(uv * face_size), ivec2(0), ivec2(int(face_size) - 1));
    float stored = texelFetch(shadow_maps, ivec3(texel, k * 6 + face), 0).r;
    float shadowed = d - bias > stored ? 1.0 : 0.0;
    if (SHADOW_CORRECTION && shadowed == 0.0) {
        // The bias hides occluders closer than b = bias * range along l: look for
        // them on screen with the DO occluder test (depth peeling included).
        vec3 l_view = mat3(frame.view) * l;
        vec3 p_view_lookup = (frame.view * vec4(p_lookup, 1.0)).xyz;
        float b = bias * range;
        int samples = frame.shadow_samples;
        for (int i = 1; i <= samples; ++i) {
            ivec2 hit;
            vec3 s = p_view_lookup + l_view * (b * float(i) / float(samples));
            if (sample_occluded(view_depth, backface_depth, s, hit)) {
                shadowed = 1.0;
                break;
            }
        }
    }
    result = vec4(shadowed);
    out_shadow = result;
}
