// The shaders compiled from this file, each with its #defines (build.rs):
// variant gtao.frag: GTAO_SKY=0
// variant gtao_sky.frag: GTAO_SKY=1

// GTAO pass (Jimenez, Wu, Pesce, Jarabo 2016, "Practical Realtime Strategies for
// Accurate Indirect Occlusion"): ground-truth ambient occlusion and its bent normal.
//
// A direction w on the hemisphere is written by a slice angle phi in [0, pi) (a plane
// through the view vector v) and an angle theta from v within that slice, with solid
// angle |sin theta| dtheta dphi. With the normal n projected into the slice (length
// |n_p|, angle gamma from v), the cosine-weighted visibility is
//   V = (1/pi) int_0^pi |n_p| int_h0^h1 cos(theta - gamma) |sin theta| dtheta dphi,
// where h0 < 0 < h1 are the horizons: the highest occluder on each side of the slice,
// clamped to the hemisphere about n (gamma +- pi/2). The inner integral is closed form
// (the paper's equation 10); the slices are the pixel's GTAO_SLICES angles, turned by
// its place in the interleaved tile, so that the blur's box averages the tile's angles.
// Unoccluded, the mean over phi is 1 (a slice alone can be above 1 on a tilted plane:
// it is not clamped before the blur, which averages the slices' angles).
//
// The bent normal is the same integral of w itself, in closed form too:
//   int cos(theta - gamma) sin^2 theta dtheta = cos(gamma) sin^3/3 + sin(gamma)(cos^3/3 - cos)
//   int cos(theta - gamma) sin theta cos theta dtheta = -cos(gamma) cos^3/3 + sin(gamma) sin^3/3
// (the t0 along the slice, t1 along v), summed over the slices and normalised.
//
// The wrappers define GTAO_SKY: gtao.frag 0, gtao_sky.frag 1, whose frame has the sky
// cameras (binding 2): the visibility is then multiplied by their cosine-weighted one,
// the world-space factor an engine applies to its screen-space AO.
#include "frame.glsl"
#include "gbuffer.glsl"
#if GTAO_SKY
#include "sky_cameras.glsl"
#endif

layout(constant_id = 22) const int GTAO_SLICES = 3;
layout(constant_id = 23) const int GTAO_STEPS = 3;

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
#if GTAO_SKY
layout(set = 1, binding = 2) uniform sampler2DArray sky_depths;
#endif

layout(location = 0) out vec4 out_gtao; // xyz: bent normal (view space), w: visibility

// The antiderivatives above, for the slice angle gamma of the normal.
float f_along(float theta, float cg, float sg) {
    float s = sin(theta), c = cos(theta);
    return cg * s * s * s / 3.0 + sg * (c * c * c / 3.0 - c);
}
float f_view(float theta, float cg, float sg) {
    float s = sin(theta), c = cos(theta);
    return -cg * c * c * c / 3.0 + sg * s * s * s / 3.0;
}

// Cosine-weighted visible arc from 0 to h (either sign) about gamma: the paper's
// (cos gamma + 2 h sin gamma - cos(2 h - gamma)) / 4.
float arc(float h, float gamma, float cg, float sg) {
    return (cg + 2.0 * h * sg - cos(2.0 * h - gamma)) * 0.25;
}

void main() {
    Pixel q = current_pixel(view_depth);
    if (is_empty_depth(q.depth)) {
        // The background: nothing to occlude (the accumulate pass shows the sky there).
        out_gtao = vec4(0.0, 0.0, 1.0, 1.0);
        return;
    }
    vec3 n = normalize(texelFetch(normals, q.px, 0).xyz);
    vec3 p = view_position(q.uv, q.depth);
    vec3 v = normalize(-p);
    float radius = frame.r_max;
    // Pixels per scene unit at P's depth, so that the steps span r_max on screen.
    float radius_px = radius * 0.5 * frame.viewport_size.y / (frame.tan_half_fov * q.depth);
    // XeGTAO's falloff: weight 1 up to r_max - range, 0 at r_max (a linear ramp between).
    float range = max(frame.gtao_falloff_range, 1e-6 * radius);
    float falloff_mul = -1.0 / range;
    float falloff_add = (radius - range) / range + 1.0;
    // The pixel's place in the tile (as the other kernels' pattern), turned into slice and
    // step offsets by the R2 sequence (Roberts' plastic-number lattice), shifted by the
    // seed. In 32-bit fixed point (the constants are 2^32 times 0.7548776662 and
    // 0.5698402910): the product wraps to the fraction exactly at any index, where a
    // float's would lose its digits.
    Kernel kernel = kernel_at(q.px, n);
    uint cells = uint(frame.tile) * uint(frame.tile);
    uint k = uint(kernel.tile_px.y) * uint(frame.tile) + uint(kernel.tile_px.x) + frame.noise_seed * cells;
    float slice_jitter = float((k * 3242174890u + 2147483648u) >> 8) * (1.0 / 16777216.0);
    float step_jitter = float((k * 2447445414u + 2147483648u) >> 8) * (1.0 / 16777216.0);

    float visibility = 0.0;
    vec3 bent = vec3(0.0);
    for (int s = 0; s < GTAO_SLICES; ++s) {
        float phi = (float(s) + slice_jitter) * (PI / float(GTAO_SLICES));
        // The slice's direction in the image plane, view space (y up), and on screen
        // (pixel rows grow downwards).
        vec3 dir = vec3(cos(phi), sin(phi), 0.0);
        vec2 step_px = vec2(dir.x, -dir.y);
        vec3 ortho = normalize(dir - dot(dir, v) * v);
        vec3 axis = cross(ortho, v);
        vec3 n_p = n - axis * dot(n, axis);
        float n_len = length(n_p);
        // A normal along the slice's axis has no part in it: the slice adds nothing.
        if (n_len < 1e-4) continue;
        float cos_g = clamp(dot(n_p, v) / n_len, -1.0, 1.0);
        float gamma = (dot(n_p, ortho) < 0.0 ? -1.0 : 1.0) * acos(cos_g);
        float sin_g = sin(gamma);
        // Horizons start at the tangent plane (no occluder): cos(gamma +- pi/2).
        float low_pos = cos(gamma + 0.5 * PI);
        float low_neg = cos(gamma - 0.5 * PI);
        float horizon_pos = low_pos;
        float horizon_neg = low_neg;
        for (int j = 0; j < GTAO_STEPS; ++j) {
            // Steps denser near P (XeGTAO's distribution power 2), at least a pixel out.
            float t = (float(j) + step_jitter) / float(GTAO_STEPS);
            float offset = 1.0 + t * t * max(radius_px - 1.0, 0.0);
            for (int side = 0; side < 2; ++side) {
                vec2 f = vec2(q.px) + 0.5 + (side == 0 ? step_px : -step_px) * offset;
                if (any(lessThan(f, vec2(0.0))) || any(greaterThanEqual(f, frame.viewport_size))) continue;
                ivec2 spx = ivec2(f);
                float sd = texelFetch(view_depth, spx, 0).r;
                if (is_empty_depth(sd)) continue;
                vec3 delta = view_position(pixel_uv(spx), sd) - p;
                float dist = length(delta);
                // A tap on P's own point (depth precision) says nothing about a horizon.
                if (dist < 1e-6 * q.depth) continue;
                float falloff_dist = length(vec3(delta.xy, delta.z * frame.gtao_depth_scale));
                float weight = clamp(falloff_dist * falloff_mul + falloff_add, 0.0, 1.0);
                float c = dot(delta / dist, v);
                if (side == 0) horizon_pos = max(horizon_pos, mix(low_pos, c, weight));
                else horizon_neg = max(horizon_neg, mix(low_neg, c, weight));
            }
        }
        // Horizon angles from v, clamped to the hemisphere about the projected normal.
        float h1 = acos(clamp(horizon_pos, -1.0, 1.0));
        float h0 = -acos(clamp(horizon_neg, -1.0, 1.0));
        h1 = gamma + min(h1 - gamma, 0.5 * PI);
        h0 = gamma + max(h0 - gamma, -0.5 * PI);
        // A normal facing away from the eye (interpolated at a silhouette) would put a
        // horizon across v: each side's arc runs from v outwards.
        h1 = max(h1, 0.0);
        h0 = min(h0, 0.0);
        visibility += n_len * (arc(h0, gamma, cos_g, sin_g) + arc(h1, gamma, cos_g, sin_g));
        float t0 = f_along(h1, cos_g, sin_g) + f_along(h0, cos_g, sin_g) - 2.0 * f_along(0.0, cos_g, sin_g);
        float t1 = f_view(h1, cos_g, sin_g) + f_view(h0, cos_g, sin_g) - 2.0 * f_view(0.0, cos_g, sin_g);
        bent += n_len * (t0 * ortho + t1 * v);
    }
    visibility /= float(GTAO_SLICES);
    // A slice's arc is at most pi/2 (a plane seen edge-on); clamped there so that depth
    // noise can never push it further. Negative only through rounding.
    visibility = clamp(visibility, 0.0, 0.5 * PI);
#if GTAO_SKY
    vec3 p_world = (frame.inv_view * vec4(p, 1.0)).xyz;
    visibility *= sky_visibility_cosine(sky_depths, p_world, to_world_dir(n), q.px, SKY_DIRECTIONS);
#endif
    // Where every slice is closed the bent normal is undefined: the normal stands in.
    float bent_len = length(bent);
    vec3 b = bent_len > 1e-6 ? bent / bent_len : n;
    out_gtao = vec4(b, visibility);
}
