// The shaders compiled from this file, each with its #defines (build.rs):
// variant ssdo.frag: WRITE_LDIR=0 WRITE_OCCLUDER_MASK=0
// variant ssdo_bounce.frag: WRITE_LDIR=1 WRITE_OCCLUDER_MASK=1
// variant ssdo_ldir.frag: WRITE_LDIR=1 WRITE_OCCLUDER_MASK=0
// variant ssdo_resting.frag: WRITE_LDIR=0 WRITE_OCCLUDER_MASK=0 RESTING_BLEND=1

// DO pass (report 2.1 step 4): direct radiance L_dir by equation 2,
//   L_dir(P) = sum_i rho/pi * L_in(w_i) * V(w_i) * cos(theta_i) * delta_omega,
// here with cosine-distributed directions w_i (samples.rs: density cos(theta) / pi), so
// that each term's cos(theta_i) delta_omega is pi / N:
//   L_dir(P) = sum_i rho/pi * L_in(w_i) * V(w_i) * pi / N,
// and plain directional-occlusion visibility (the mean of V, cosine-weighted) for the
// debug views.
//
// L_in is the sky, filtered over each sample's solid angle, plus the point lights. For
// a point light the report weights each sample by the absorb coefficient
// max(0, w_i . l) (2.2.4); here those weights are normalised so that an unoccluded
// surface receives exactly I cos(theta_l) / d^2, the light's physical irradiance, and
// occlusion removes the fraction of the lobe around l that is blocked. With shadow maps,
// each light's term is also scaled by its own shadow factor (equation 4 per light).
//
// V is the screen-space occluder test (occlusion.glsl); for the sky, with the sky
// cameras (SKY_VISIBILITY), also theirs: a direction is open to the sky only where both
// see nothing in the way (sky_cameras.glsl, src/render/passes/sky_cameras.rs), except
// that a screen-space hit past an opening is left to the sky camera alone (below).
#ifndef RESTING_BLEND
#define RESTING_BLEND 0
#endif
#include "frame.glsl"
#include "gbuffer.glsl"
#include "color.glsl"
#include "sky.glsl"
#include "lights.glsl"
#include "tangent.glsl"
#include "occlusion.glsl"
#include "shadow.glsl"
#include "sky_cameras.glsl"

// The wrappers define WRITE_LDIR (L_dir itself, for the bounce's senders and the
// ldir_raw view) and WRITE_OCCLUDER_MASK (for the bounce): ssdo.frag neither,
// ssdo_ldir.frag the first, ssdo_bounce.frag both. Without them the pass writes the
// ratio alone, one attachment; ssdo_resting.frag writes the ratio and a resting view's
// temporal blend (RESTING_BLEND).

// The second group of four absorb weights is accumulated only where the scene has more
// than four lights (LIGHT_SLOTS: lights.glsl).
const bool MORE_THAN_FOUR_LIGHTS = LIGHT_SLOTS > 4;

// Inputs, set 1 (SsdoPass in src/render/passes/ssdo.rs binds them in this order).
layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
// Front and back depth of the occluder test, with its far-field levels (layer 0) and
// the wide view (layer 1, when WIDE_VIEW).
layout(set = 1, binding = 3) uniform sampler2DArray depth_pyramid;
layout(set = 1, binding = 4) uniform sampler2DArray sample_directions;
layout(set = 1, binding = 5) uniform sampler2D shadow_factors;
// The sky cameras (SKY_VISIBILITY): a direction is open to the sky only where they see
// nothing between P and the sky either. Without them the pyramid stands in, unread.
layout(set = 1, binding = 6) uniform sampler2DArray sky_depths;

#if WRITE_LDIR
// rgb: L_dir, a: visibility. With SENDER_LEVELS > 1 (bounce_prefilter) the bounce reads
// it averaged over each sample's footprint, from mip levels the pass makes by blits:
// then rgb is L_dir times the texel's sender coverage (1 where its surface sends
// indirect light, 0 for the background and surfaces without the bounce flag) and a is
// that coverage, so that a coarse texel's rgb / a is the mean over its senders alone
// (the sky seen past a silhouette is not a sender).
layout(location = 1) out vec4 out_ldir;
layout(constant_id = 19) const int SENDER_LEVELS = 1;
#endif
// L_dir over the same sum with V = 1 everywhere, per channel, and visibility: what the
// blur smooths. Blurring L_dir itself would also smooth the light's own variation (a
// hotspot under a lamp lost a third of its peak); the ratio carries only the occlusion
// and its sampling noise, and the accumulate pass multiplies it back onto the exact
// unoccluded diffuse term.
layout(location = 0) out vec4 out_ratio;
#if RESTING_BLEND
// A resting view's temporal blend, made here where the frame's ratio is written
// (history.glsl; ssdo_resting.frag, the ratio alone): the accumulated ratio, L_ind (none
// here: zero), the history's meta and the moments, the temporal pass's outputs, which
// the frame then leaves out.
#define HISTORY_BINDING 7
#include "history.glsl"
layout(location = 1) out vec4 out_accumulated_ratio;
layout(location = 2) out vec4 out_accumulated_lind;
layout(location = 3) out vec4 out_history_meta;
layout(location = 4) out vec4 out_moments;
#endif
// The ratio written, and at rest (RESTING_BLEND) blended into the history.
void write_ratio(vec4 ratio) {
    out_ratio = ratio;
#if RESTING_BLEND
    Blended b = blend_at_rest(ivec2(gl_FragCoord.xy), ratio, vec4(0.0), false);
    out_accumulated_ratio = b.ratio;
    out_accumulated_lind = b.lind;
    out_history_meta = b.meta;
    out_moments = b.moments;
#endif
}
#if WRITE_OCCLUDER_MASK
// Which samples found an occluder, and with K points per direction at which step
// (record_occluder in occlusion.glsl). The bounce pass reads it instead of repeating the
// occluder test (the report's second deficiency).
layout(location = 2) out uvec2 out_occluders;
#endif

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    vec2 uv = q.uv;
    float depth = q.depth;
    if (is_empty_depth(depth)) {
        // Background: the sky as seen through the pixel, fully visible.
#if WRITE_LDIR
        if (SENDER_LEVELS > 1) out_ldir = vec4(0.0);
        else out_ldir = vec4(safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv)))), 1.0);
#endif
        write_ratio(vec4(1.0));
#if WRITE_OCCLUDER_MASK
        out_occluders = uvec2(0u);
#endif
        return;
    }
    vec3 rho = texelFetch(albedo, px, 0).rgb;
    vec4 normal_texel = texelFetch(normals, px, 0);
    vec3 n = normal_texel.xyz;
    vec3 p = view_position(uv, depth);
    // World position and normal, for the sky cameras' test.
    vec3 p_world = (frame.inv_view * vec4(p, 1.0)).xyz;
    vec3 n_world = to_world_dir(n);
    Kernel kernel = kernel_at(px, n);
    mat3 frame_n = kernel.frame_n;
    ivec2 tile_px = kernel.tile_px;
    int count = kernel.count;
    float radius = kernel.radius;

    // The absorb weights of up to eight lights, four at a time: column k of tangent_lights
    // holds component k of each light's direction in the normal's frame, so that one
    // matrix-vector product gives the four dot products (no arrays indexed per sample).
    mat3x4 lights_lo = mat3x4(0.0);
    mat3x4 lights_hi = mat3x4(0.0);
    for (int j = 0; j < LIGHT_SLOTS; ++j) {
        vec3 e;
        vec3 l = light_direction(j, p, e) * frame_n;  // transpose(frame_n) * l
        if (j < 4) {
            lights_lo[0][j] = l.x;
            lights_lo[1][j] = l.y;
            lights_lo[2][j] = l.z;
        } else {
            lights_hi[0][j - 4] = l.x;
            lights_hi[1][j - 4] = l.y;
            lights_hi[2][j - 4] = l.z;
        }
    }
    vec4 all_lo = vec4(0.0), all_hi = vec4(0.0), visible_lo = vec4(0.0), visible_hi = vec4(0.0);

    // Sky sums over the visible and over all directions. A constant sky needs only the
    // count of visible directions (every weight is pi / N); a map needs colours.
    vec3 sky_sum = vec3(0.0);
    vec3 sky_open = vec3(0.0);
    float visible = 0.0;
#if WRITE_OCCLUDER_MASK
    uvec2 occluders = uvec2(0u);
#endif
    for (int i = 0; i < count; ++i) {
        vec4 s = kernel_sample(sample_directions, kernel, i);
        vec3 offset = frame_n * s.xyz;           // lambda_i * w_i in view space
        // s.w = lambda_i >= 0.05 (MIN_STEP in samples.rs): the division is safe.
        float inv_lambda = 1.0 / s.w;
        vec3 w = offset * inv_lambda;
        // Blocked within r_max (one point, or K along the direction: occlusion.glsl).
        ivec2 hit;
        int step;
        bool past_opening;
        bool occluded = direction_occluded_past(depth_pyramid, px, p, offset, s.w, radius, hit, step, past_opening);
        float v = occluded ? 0.0 : 1.0;
        vec3 w_world = to_world_dir(w);
        // Open to the sky: the screen-space test and the sky camera nearest w both see
        // nothing in the way (the camera jittered per pixel and sample: sky_camera_open). The
        // lights keep the screen-space test alone: a point light stands inside the scene,
        // and a sky camera's occluder may lie beyond it.
        // A screen-space hit past an opening (the direction was seen against nothing
        // first: through a window, over a wall; occlusion.glsl) is one the eye cannot
        // judge: the point lies behind a surface of unknown thickness, outside the room
        // as often as inside the wall. There the sky camera decides alone. (Trusting it
        // for every hit beyond a near field instead moved the low sun's shadow: its
        // snap to 256 directions is coarser than the screen's test of a wall in view.)
        float v_sky = v;
        bool decided_by_camera = !occluded || past_opening;
        if (SKY_VISIBILITY && decided_by_camera) {
            v_sky = sky_camera_open(sky_depths, p_world, n_world, w_world, sky_hash2(uint(px.x) * 64u + uint(i), uint(px.y)));
        }
#if WRITE_OCCLUDER_MASK
        // The bounce's sender: the screen's hit, unless the sky camera decided (then
        // the occluder, if any, is one no view of the eye contains: HIDDEN).
        record_occluder(occluders, i, occluded && !(SKY_VISIBILITY && decided_by_camera), step);
        if (SKY_VISIBILITY && decided_by_camera && v_sky == 0.0) record_hidden(occluders, i);
#endif
        visible += v_sky;
        if (SKY_IS_MAP) {
            // The direction's cosine is in its density: the radiance alone.
            vec3 sky_in = sky_radiance_sample(w_world);
            sky_sum += sky_in * v_sky;
            sky_open += sky_in;
        }
        // The absorb weights max(0, w . l) for four lights at once (w's cos(theta) is in
        // its density, as for the sky).
        vec3 t = s.xyz * inv_lambda;
        vec4 a = max(lights_lo * t, vec4(0.0));
        all_lo += a;
        visible_lo += a * v;
        if (MORE_THAN_FOUR_LIGHTS) {
            a = max(lights_hi * t, vec4(0.0));
            all_hi += a;
            visible_hi += a * v;
        }
    }
    float visibility = visible / float(count);
    if (!SKY_IS_MAP) {
        sky_sum = frame.sky_radiance * visible;
        sky_open = frame.sky_radiance * float(count);
    }
    // Each direction's weight pi / N = delta_omega / 2: with nothing occluded the sky's
    // irradiance is exactly pi L_sky for a constant sky, whatever the pattern.
    vec3 irradiance = sky_sum * (0.5 * frame.delta_omega);
    vec3 irradiance_open = sky_open * (0.5 * frame.delta_omega);
    // The same with every light's shadow factor and cosine lifted: the ratio's stand-in
    // where nothing lights the surface (below).
    vec3 irradiance_unshadowed = irradiance;
    vec3 irradiance_open_unshadowed = irradiance_open;
    vec4 shadows = shadow_factors_at(shadow_factors, q.out_px);
    for (int j = 0; j < LIGHT_SLOTS; ++j) {
        vec3 e;
        vec3 l = light_direction(j, p, e);
        // An off light's terms are multiplied by 0 (a mask, not a branch: the unrolled
        // loop stays straight).
        e *= light_on(j) ? 1.0 : 0.0;
        float cos_l = max(dot(n, l), 0.0);
        float all_j = j < 4 ? all_lo[j] : all_hi[j - 4];
        float visible_j = j < 4 ? visible_lo[j] : visible_hi[j - 4];
        // With few samples no direction may fall inside the light's lobe; the plain
        // visibility then stands in for the lobe's.
        float lobe_v = all_j > 1e-6 ? visible_j / all_j : visibility;
        // A light with a shadow map gets its visibility from the map alone
        // (light_unshadowed): the lobe would occlude it a second time. DO's lobe stands
        // in for the visibility of lights without one.
        if (HAS_SHADOWS && frame.lights[j].info.y >= 0) lobe_v = 1.0;
        // The shadow factors are at the pass's own size (half-sized at half resolution).
        vec3 e_cos = e * cos_l;
        vec3 e_lit = e_cos * light_unshadowed(shadows, j);
        irradiance += e_lit * lobe_v;
        irradiance_open += e_lit;
        irradiance_unshadowed += e * lobe_v;
        irradiance_open_unshadowed += e;
    }
#if WRITE_LDIR
    vec3 l_dir = safe_radiance(rho / PI * irradiance);
    if (SENDER_LEVELS > 1) {
        float coverage = sends_indirect(normal_texel) ? 1.0 : 0.0;
        out_ldir = vec4(l_dir * coverage, coverage);
    } else {
        out_ldir = vec4(l_dir, safe_unit(visibility));
    }
#endif
    // Both sums come from the same samples, so the ratio is 1 exactly where no direction
    // is occluded, and at most 1 (visible terms are a subset of all terms). Where shadows
    // or the light's side leave nothing lighting the surface, the ratio multiplies zero
    // here, but the blur and the upsample carry it to lit neighbours (at half resolution
    // a whole texel may be in shadow while some of its pixels are lit): it is then the
    // ratio with the shadows and cosines lifted, what the neighbours just outside the
    // shadow or the terminator have (the plain visibility stood in before, and darkened
    // shadow-mapped lights at shadow edges by up to half at half resolution:
    // tests/bounce_shadows.rs). With no light and no sky at all, the visibility.
    vec3 ratio = vec3(visibility);
    for (int c = 0; c < 3; ++c) {
        if (irradiance_open[c] > 1e-12) {
            ratio[c] = clamp(irradiance[c] / irradiance_open[c], 0.0, 1.0);
        } else if (irradiance_open_unshadowed[c] > 1e-12) {
            ratio[c] = clamp(irradiance_unshadowed[c] / irradiance_open_unshadowed[c], 0.0, 1.0);
        }
    }
    write_ratio(vec4(ratio, safe_unit(visibility)));
#if WRITE_OCCLUDER_MASK
    out_occluders = occluders;
#endif
}
