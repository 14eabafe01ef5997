// The occluder test shared by DO (equation 2), the bounce (equation 3) and the DO
// shadow correction (report 1.2.4).
#ifndef OCCLUSION_GLSL
#define OCCLUSION_GLSL
#include "frame.glsl"

// Depth peeling (report fig. 5): with the back-face depth, a sample is an occluder only
// between the front and the back face at its pixel.
layout(constant_id = 1) const bool USE_BACKFACE = true;

// Tolerance of the depth comparison: 1e-4 of the depth (fp32 view depth is exact to
// ~1e-7 relative, so this is well above rounding, including at near = 1e-4,
// far = 1e5), 1 % of r_max, and the surface's own depth change across one pixel (the
// G-buffer's second channel): a sample lies anywhere inside its pixel, so a plane seen
// at a grazing angle would otherwise occlude itself between pixel centres.
float occlusion_bias(float depth, float pixel_slope) {
    return depth * 1e-4 + frame.r_max * 0.01 + pixel_slope;
}

// Whether view-space sample point s is hidden from the eye by the surface at its pixel.
// `px` receives the pixel it projects to (valid when this returns true).
// The early returns stay: a branch-free version (with a branch-free projection)
// made the DO pass 3 % faster, but under it lavapipe 22.3's resident memory grew by 8 MB
// over the 10,000-frame soak (tests/soak.rs), against 0.3 MB with this one.
bool sample_occluded(sampler2D front_depth, sampler2D back_depth, vec3 s, out ivec2 px) {
    // Report 2.2.3: a sample outside the frustum has no surface point: visible.
    if (!project_to_pixel(s, px)) return false;
    vec2 front_slope = texelFetch(front_depth, px, 0).rg;
    float front = front_slope.x;
    if (is_empty_depth(front)) return false;
    float ds = -s.z;
    float bias = occlusion_bias(ds, front_slope.y);
    if (ds <= front + bias) return false;
    if (USE_BACKFACE) {
        float back = texelFetch(back_depth, px, 0).r;
        // Behind the back face: the direction passes behind a thin object.
        if (ds > back + bias) return false;
    }
    return true;
}

// Distance from P, as a fraction of r_max, of point k of K along a direction whose
// sample has step lambda: the K points stratify [0, 1], jittered by lambda. (Spaced
// quadratically, densest near P, they did worse: docs/design/algorithm.md.)
float direction_point(int k, int count, float lambda) {
    return (float(k) + lambda) / float(count);
}

// The far field (src/render/passes/depth_pyramid.rs): levels of the depth pyramid the
// test may read; 1 tests every tap at full resolution.
layout(constant_id = 10) const int PYRAMID_LEVELS = 1;

// At half resolution the pyramid has no full-resolution level: its level m is level
// m + 1 of the full chain (texel (x, y) of its first level is pixel (2x, 2y), the pixel
// a half-resolution DO texel stands for), and the taps that would read level 0 read
// that one. PYRAMID_LEVELS counts the image's levels.
layout(constant_id = 15) const bool PYRAMID_HALF_BASE = false;
const int PYRAMID_BASE = PYRAMID_HALF_BASE ? 1 : 0;

// Taps within 2^LOG_FULL_RESOLUTION pixels of P read level 0, farther ones the level
// whose texels are about 1/8 of their distance (SAO's LOG_MAX_OFFSET = 3): contact
// detail at full resolution, distant taps from a level that stays in the cache.
const int LOG_FULL_RESOLUTION = 3;

// Texels of the pyramid image's level 0 (either layer): the frame's size, or half of it
// rounded up where the image starts at level 1.
ivec2 pyramid_size() {
    return PYRAMID_HALF_BASE ? (ivec2(frame.viewport_size) + 1) >> 1 : ivec2(frame.viewport_size);
}

// The pyramid texel (layer 0) of the tap at pixel `px`, on the level that its distance
// from P's pixel `p_px` selects.
ivec3 pyramid_texel(ivec2 p_px, ivec2 px, out int level) {
    level = 0;
    ivec2 texel = px;
    if (PYRAMID_LEVELS > 1 || PYRAMID_HALF_BASE) {
        ivec2 d = abs(px - p_px);
        // floor(log2(m)), findMSB(m), read from the exponent of m as a float (exact: m
        // is below 2^24): a conversion and a shift, where AVX2 has no vector
        // count-leading-zeros for llvmpipe's findMSB. m = 0, P's own pixel, gives -127
        // (findMSB: -1), clamped to the finest level alike.
        int msb = (floatBitsToInt(float(max(d.x, d.y))) >> 23) - 127;
        int chain_level = clamp(msb - LOG_FULL_RESOLUTION, PYRAMID_BASE, PYRAMID_LEVELS - 1 + PYRAMID_BASE);
        level = chain_level - PYRAMID_BASE;
        // An odd size rounds down at each level (the half-sized first one rounds up):
        // the last row or column of pixels falls in the level's last texel.
        ivec2 size = max(pyramid_size() >> level, ivec2(1));
        texel = min(px >> chain_level, size - 1);
    }
    return ivec3(texel, 0);
}

// The wide view (src/render/passes/wide_view.rs): the additional camera's nearest front
// and back faces' linear depths, seen from the eye through a frustum wide_view times
// wider, in layer 1 of the pyramid at its level 0's size. WIDE_VIEW says the pyramid
// has it (the renderer leaves it out of a frame whose frustum holds the whole scene).
layout(constant_id = 16) const bool WIDE_VIEW = false;

// sample_occluded with the depth pyramid: the same test, on the texel of the level that
// the tap's screen distance from P's pixel `p_px` selects: the 2^k block holding the
// tap's pixel, whose texel is one of the block's level-0 pixels (which one is the
// blit's choice). The tolerance keeps the level-0 pixel's depth change: scaling it with
// the block (the texel's depth may be off by that much) made distant floors and ceilings
// too tolerant to occlude (default scene, sky only, r_max 5.5, 8 points per direction:
// FLIP 0.236 against 0.210 at full resolution; unscaled 0.212).
// `reach` is how far the direction's depth moves from one of its points to the next: a
// point behind the back face but less than that behind the front one has just crossed
// the surface (the step before was in front of it), the crossing test of screen-space
// ray marching, so a wall thinner than a step still blocks the direction.
// With a wide view, a point outside the G-buffer is tested the same way against layer
// 1 (px is then -1: such an occluder has no pixel of the frame, and sends nothing).
// Only the texel's address differs: lavapipe runs both sides of a divergent branch, so
// one fetch after it serves both.
bool sample_occluded_far(sampler2DArray pyramid, ivec2 p_px, vec3 s, float reach, out ivec2 px, inout bool saw_empty) {
    float ds = -s.z;
    int level = 0;
    ivec3 texel;
    float wide_slope = 0.0;
    bool on_screen = project_to_pixel(s, px);
    if (on_screen) {
        texel = pyramid_texel(p_px, px, level);
    } else {
        // Report 2.2.3: without a wide view, a sample outside the frustum has no surface
        // point: visible.
        // WIDE_VIEW implies wide_tan_half_fov >= 1.5 tan_half_fov > 0.
        if (!WIDE_VIEW || ds < frame.camera_near) return false;
        vec2 wide_uv = vec2(s.x / (frame.wide_tan_half_fov * frame.aspect), -s.y / frame.wide_tan_half_fov) * (0.5 / ds) + 0.5;
        // Outside the wide frustum too, nothing is known: visible.
        if (any(lessThan(wide_uv, vec2(0.0))) || any(greaterThanEqual(wide_uv, vec2(1.0)))) return false;
        ivec2 size = pyramid_size();
        px = ivec2(-1);
        texel = ivec3(min(ivec2(wide_uv * vec2(size)), size - 1), 1);
        // MIN blending keeps no slope: the tolerance takes the depth change across four
        // wide texels of a surface at 45 degrees, so that a plane seen at a grazing
        // angle does not occlude points just above it between texel centres.
        wide_slope = 8.0 * frame.wide_tan_half_fov / float(size.y) * ds;
    }
    vec4 depths = texelFetch(pyramid, texel, level);
    float front = depths.x;
    if (is_empty_depth(front)) {
        saw_empty = true;
        return false;
    }
    float bias = occlusion_bias(ds, on_screen ? depths.y : wide_slope);
    if (ds <= front + bias) return false;
    // Behind the back face, and farther behind the front one than a step's reach: the
    // direction passes behind a thin object.
    if (USE_BACKFACE && ds > max(depths.z, front + reach) + bias) return false;
    return true;
}

// Points tested along each DO direction (direction_steps): a constant, so that the usual
// single test compiles without a loop around it.
layout(constant_id = 8) const int DIRECTION_STEPS = 1;

// Point k of the K along unit direction w from P, in view space, for DO and the bounce
// alike (the bounce computes the sender's pixel from the step DO found: the same
// expression gives the same pixel).
vec3 direction_position(vec3 p, vec3 w, float lambda, float radius, int k) {
    return p + w * (radius * direction_point(k, DIRECTION_STEPS, lambda));
}

// Whether the direction of a sample is blocked, for DO and the bounce alike: `offset`
// is lambda_i w_i in view space, `lambda` its step. One point (the report): the sample
// point at lambda_i r_max; the loop is absent, since on lavapipe even a one-pass loop
// with a break costs a quarter of the DO pass. K > 1 points (multiple sampling, report
// 1.2.2, fig. 5 right): blocked if any of K points stratified over [0, r_max] along the
// direction is, at (k + lambda_i) r_max / K. The report's K points between P and the
// sample point cover only lambda_i r_max of the direction: with a room-scale r_max, a
// direction blocked beyond its sample point (a ceiling above the floor) looked open.
// `hit` receives the pixel of the nearest occluded point: the first surface along the
// direction, the bounce's sender; `step` its index k (0 with one point).
// `past_opening` says whether a point before the occluded one (or the single point of an
// open direction) was seen against nothing (the background through a window, over a
// wall): the direction left the surfaces the eye sees through an opening, and what hides
// its later points may lie anywhere behind them (a wall seen from inside the room is a
// surface of unknown thickness). Where the sky cameras exist, DO asks them instead.
bool direction_occluded_past(sampler2DArray pyramid, ivec2 p_px, vec3 p, vec3 offset, float lambda, float radius, out ivec2 hit, out int step, out bool past_opening) {
    step = 0;
    past_opening = false;
    if (DIRECTION_STEPS == 1) return sample_occluded_far(pyramid, p_px, p + offset * radius, 0.0, hit, past_opening);
    // lambda >= 0.05 (MIN_STEP in samples.rs): the division is safe.
    vec3 w = offset * (1.0 / lambda);
    // The points are r_max / K apart along w: their view depths, |w.z| r_max / K.
    float reach = abs(w.z) * radius / float(DIRECTION_STEPS);
    for (int k = 0; k < DIRECTION_STEPS; ++k) {
        if (sample_occluded_far(pyramid, p_px, direction_position(p, w, lambda, radius, k), reach, hit, past_opening)) {
            step = k;
            return true;
        }
    }
    return false;
}

bool direction_occluded(sampler2DArray pyramid, ivec2 p_px, vec3 p, vec3 offset, float lambda, float radius, out ivec2 hit, out int step) {
    bool past_opening;
    return direction_occluded_past(pyramid, p_px, p, offset, lambda, radius, hit, step, past_opening);
}

// The occluder record DO leaves for the bounce (a 64-bit RG32UI texel). With one point
// per direction, bit i says sample i is occluded (64 samples). With K > 1 points, nibble
// i holds 1 + the step that found the occluder, 0 for an open direction (16 samples,
// 1 + k <= K <= 14 below HIDDEN): the bounce then computes the sender's pixel instead of
// marching again.
// Samples past the record are tested by the bounce itself.
const int RECORDED_SAMPLES = DIRECTION_STEPS == 1 ? 64 : 16;

// With K > 1 points, nibble value HIDDEN (above any step's 1 + k <= 14) marks a sample
// whose direction the screen-space test left open and the sky cameras closed
// (record_hidden): its occluder is one no view of the eye contains.
const uint HIDDEN = 15u;

void record_hidden(inout uvec2 record, int i) {
    if (DIRECTION_STEPS == 1 || i >= RECORDED_SAMPLES) return;
    record[i >> 3] |= HIDDEN << uint(4 * (i & 7));
}

void record_occluder(inout uvec2 record, int i, bool occluded, int step) {
    if (!occluded || i >= RECORDED_SAMPLES) return;
    if (DIRECTION_STEPS == 1) {
        record[i >> 5] |= 1u << uint(i & 31);
    } else {
        record[i >> 3] |= uint(step + 1) << uint(4 * (i & 7));
    }
}

#endif
