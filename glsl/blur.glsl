// The shaders compiled from this file, each with its #defines (build.rs):
// variant blur.frag: SOURCES=1
// variant blur2.frag: SOURCES=2
// variant blur2_guided.frag: SOURCES=2 GUIDED=1
// variant blur_guided.frag: SOURCES=1 GUIDED=1

// Geometry-aware separable blur (the fix of the report's conclusion: its Gaussian
// blurred across edges). Weights: a box of width 2R, whose half-weighted end taps
// cancel the M-periodic interleaved sample pattern exactly when 2R is a multiple of M;
// exp(-h / (sigma z)) on the tap's distance h from the centre's tangent plane, relative
// to the centre's depth z; max(0, n.n')^p on normals. The plane distance, not the depth
// difference: on a floor seen at a grazing angle the depth changes fast from row to
// row, and a depth weight blurred it along the rows only (FLIP 0.0001-0.0005 lower on
// six of eight references, docs/design/algorithm.md).
// Used for L_dir, SSAO, L_ind and shadows, once per direction. The wrappers blur.frag
// and blur2.frag set SOURCES: with 2, two buffers share one set of weights (L_dir and
// L_ind together), so the depth and normal taps are fetched once for both. At half
// resolution (HALF_RESOLUTION, gbuffer.glsl) the taps step over half-sized texels and
// their weights come from the pixels the texels stand for.
// GUIDED (the wrappers blur_guided.frag, blur2_guided.frag: the DO blur under temporal
// accumulation) adds SVGF's luminance weight (Schied et al., HPG 2017):
// exp(-|l - l0| / (sigma_l sd + floor)) on the first source's luminance, sd the standard
// deviation of the centre's accumulated mean (temporal.frag's moments). Noise moves l by
// about sd and is blurred as before; a difference of many sd is signal (a contact
// shadow's edge on one plane), which the blur would bias; as the history grows sd falls
// and the blur fades to what the frames resolve.
#ifndef GUIDED
#define GUIDED 0
#endif
#include "color.glsl"
#include "frame.glsl"
#include "gbuffer.glsl"

layout(set = 1, binding = 0) uniform sampler2D source;
layout(set = 1, binding = 1) uniform sampler2D normals; // xyz: normal, |w|: linear depth (0: empty)
#if SOURCES == 2
layout(set = 1, binding = 2) uniform sampler2D source2;
layout(location = 1) out vec4 out_value2;
#endif
#if GUIDED
layout(set = 1, binding = SOURCES + 1) uniform sampler2D moments; // y: variance of the mean (< 0: unknown)
#endif

layout(push_constant) uniform BlurPush {
    ivec4 step_radius;  // xy: pixel step (1,0) or (0,1); z: radius R
    vec4 weights;       // x: relative depth sigma; y: normal exponent p; z: luminance sigma_l (GUIDED)
} blur;

layout(location = 0) out vec4 out_value;

// max(0, c)^p; pow(0, 0) is undefined in GLSL, so p = 0 (normals ignored) is spelled out.
float normal_weight(float c, float p) {
    return p > 0.0 ? pow(max(c, 0.0), p) : 1.0;
}

// The luminance tolerance's floor: a difference within it, two steps of half precision
// just below 1 (2^-11 each), is rounding, not signal; it also keeps the division finite
// where the variance is 0.
const float LUMA_FLOOR = 1e-3;

#if GUIDED
// The variance of the mean around px, SVGF's 3 x 3 Gaussian prefilter of it (Schied et
// al. 2017, section 4.4): a few frames of a few directions estimate a texel's variance
// poorly, and where every sample of every frame happened to agree (all unoccluded) the
// texel's own estimate is 0, which made the tolerance the floor's and kept the texel
// out of the blur: single black texels of L_ind on the default scene's spheres. Taps of
// unknown variance (< 0: a short history, the background) or outside the written part
// are left out; < 0 when the centre's is unknown.
float filtered_variance(ivec2 px) {
    float centre = texelFetch(moments, px, 0).y;
    if (centre < 0.0) return centre;
    float sum = 0.0, total = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            ivec2 q = px + ivec2(x, y);
            if (!is_written_texel(q)) continue;
            float v = texelFetch(moments, q, 0).y;
            if (v < 0.0) continue;
            float w = float((2 - abs(x)) * (2 - abs(y)));
            sum += v * w;
            total += w;
        }
    }
    // total >= 4 (the centre, whose variance is known and which is written).
    return sum / total;
}
#endif

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(source, px, 0);
#if SOURCES == 2
    vec4 centre2 = texelFetch(source2, px, 0);
#endif
    vec4 g0 = texelFetch(normals, geometry_pixel(px), 0);
    float d0 = depth_of(g0);
    if (d0 <= 0.0) {
        out_value = centre;
#if SOURCES == 2
        out_value2 = centre2;
#endif
        return;
    }
    vec3 n0 = g0.xyz;
    vec3 p0 = view_position(pixel_uv(geometry_pixel(px)), d0);
    ivec2 step = blur.step_radius.xy;
    int radius = blur.step_radius.z;
    // sigma is relative to depth, so the tolerance scales with distance; the floor keeps
    // the division finite for any depth the G-buffer can hold.
    float inv_sigma = 1.0 / max(blur.weights.x * d0, 1e-20);
    vec4 sum = centre;
#if SOURCES == 2
    vec4 sum2 = centre2;
#endif
    float total = 1.0;
#if GUIDED
    // 1 / tolerance, or 0 (luminance ignored) where sigma_l is 0 or the variance is not
    // known yet (too short a history, the background).
    float variance = filtered_variance(px);
    float l0 = luminance(centre.rgb);
    float inv_luma_tolerance =
        blur.weights.z > 0.0 && variance >= 0.0 ? 1.0 / (blur.weights.z * sqrt(variance) + LUMA_FLOOR) : 0.0;
#endif
    for (int k = -radius; k <= radius; ++k) {
        if (k == 0) continue;
        ivec2 q = px + step * k;
        // Only the visible part holds the blurred buffer (the guard band is G-buffer only).
        if (!is_written_texel(q)) continue;
        vec4 g = texelFetch(normals, geometry_pixel(q), 0);
        float d = depth_of(g);
        if (d <= 0.0) continue;
        vec3 n = g.xyz;
        ivec2 gq = geometry_pixel(q);
        float plane_distance = abs(dot(n0, view_position(pixel_uv(gq), d) - p0));
        vec4 value = texelFetch(source, q, 0);
        float w = (abs(k) == radius ? 0.5 : 1.0)
            * exp(-plane_distance * inv_sigma)
            * normal_weight(dot(n0, n), blur.weights.y);
#if GUIDED
        w *= exp(-abs(luminance(value.rgb) - l0) * inv_luma_tolerance);
#endif
        sum += value * w;
#if SOURCES == 2
        sum2 += texelFetch(source2, q, 0) * w;
#endif
        total += w;
    }
    // total >= 1 (the centre), so the division is safe.
    out_value = sum / total;
#if SOURCES == 2
    out_value2 = sum2 / total;
#endif
}
