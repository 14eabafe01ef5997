#version 450
// Temporal accumulation (src/render/passes/temporal.rs): this frame's DO ratio and L_ind
// blended with last frame's, reprojected. Each pixel's history is read bilinearly where
// its surface point was in the previous frame's image (frame.reproject), from the taps
// that showed the same surface; it is dropped where none did (its depth or normal
// differ: disocclusion), clipped to the mean +- one standard deviation of this frame's
// 3x3 neighbourhood while the view moves (what the surface saw of the screen has
// changed: no ghost), and weighted 1/(n + 1) for a history of n
// frames, at least 1/cap: the running mean of the last frames, an exponential average
// once n reaches the cap. A resting view is not clamped: its scene and view are those
// of its history (any setting change, the model's turn included, restarts the
// history), and a clamp to one noisy frame's local range would hold the mean near that
// frame (measured: the bunny's FLIP rose from 8 to 32 frames with it).
// At half resolution (gbuffer.glsl) texel t stands for pixel 2t, as in the DO pass:
// the history is half-sized, and the blur and the accumulate pass's upsample follow.
#include "color.glsl"
#include "frame.glsl"
#include "gbuffer.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D current_ratio;
layout(set = 1, binding = 3) uniform sampler2D current_lind;
#define HISTORY_BINDING 4
#include "history.glsl"

// L_ind is accumulated too (the frame has the bounce).
layout(constant_id = 4) const bool HAS_INDIRECT = false;
// The view moved since the last frame: reproject and clamp the history. False: the
// resting view's pipeline (the same view-projection as the last frame, bit for bit,
// with history; renderer.rs view_resting), where texel t's history is texel t's, the
// same surface seen the same way, so it neither reprojects, tests nor clamps, and reads
// no G-buffer. (The pass has a pipeline for each, chosen per frame: a branch on a
// uniform cost as much as the clamp on lavapipe.)
layout(constant_id = 18) const bool MOVING_VIEW = true;
// The history starts with this frame (frame.history_frames is 0: a fresh accumulation,
// or the first frame after a setting change): nothing to reproject, test or clamp, so
// this frame's values become the history, one frame long. Its own pipeline: the moving
// view's cost three times as much (9 against 3 ms at 640 x 360 on lavapipe), all of it
// spent on a history whose every texel it then dropped.
layout(constant_id = 21) const bool FRESH_HISTORY = false;

layout(location = 0) out vec4 out_ratio;
layout(location = 1) out vec4 out_lind;
layout(location = 2) out vec4 out_meta; // view depth, history frames, world normal (octahedral)
// x: the running mean of the ratio's luminance squared (its second moment); y: the
// variance of the accumulated mean's luminance, or -1 where fewer than MIN_MOMENT_FRAMES
// frames make it and while the view moves (the blur, blur.glsl, then ignores
// luminance). SVGF's temporal variance (Schied et al., HPG 2017), of the mean rather
// than of one frame: the blur tells noise from signal by it, and blurs less as the
// history converges.
layout(location = 3) out vec4 out_moments;

// Octahedral map of a unit vector to [-1, 1]^2 and back (Meyer et al. 2010).
vec2 oct_encode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 e = n.xy;
    if (n.z < 0.0) e = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return e;
}

vec3 oct_decode(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    // |n| >= 1/sqrt(3) for any input: the normalisation is safe.
    return normalize(n);
}

// The history `h` clipped to the box mean +- sigma (per channel, from the first and
// second moments `m1`, `m2`): moved along the line to the mean until it is inside, and
// left as it is where it already is. A floor of 1e-4 on sigma (of values in [0, 1] for
// the ratio; L_ind is radiance, where it is far below any visible step) keeps a flat
// neighbourhood's box from having no width: the division is then safe, and a history
// equal to the mean within that stays.
vec4 clip_to_box(vec4 h, vec4 m1, vec4 m2) {
    vec4 sigma = max(sqrt(max(m2 - m1 * m1, vec4(0.0))), vec4(1e-4));
    vec4 v = (h - m1) / sigma;
    vec4 a = abs(v);
    float outside = max(max(a.x, a.y), max(a.z, a.w));
    return outside > 1.0 ? m1 + (h - m1) / outside : h;
}

void main() {
    if (!MOVING_VIEW) {
        ivec2 t = ivec2(gl_FragCoord.xy);
        vec4 ratio = texelFetch(current_ratio, t, 0);
        Blended b = blend_at_rest(t, ratio, HAS_INDIRECT ? texelFetch(current_lind, t, 0) : vec4(0.0), HAS_INDIRECT);
        out_ratio = b.ratio;
        out_lind = b.lind;
        out_meta = b.meta;
        out_moments = b.moments;
        return;
    }
    Pixel q = current_pixel(view_depth);
    ivec2 t = q.out_px;
    vec4 ratio = texelFetch(current_ratio, t, 0);
    vec4 lind = HAS_INDIRECT ? texelFetch(current_lind, t, 0) : vec4(0.0);
    if (is_empty_depth(q.depth)) {
        out_ratio = ratio;
        out_lind = lind;
        out_meta = vec4(frame.camera_far, 0.0, 0.0, 0.0);
        out_moments = vec4(0.0, -1.0, 0.0, 0.0);
        return;
    }
    vec3 n_world = normalize(mat3(frame.inv_view) * texelFetch(normals, q.px, 0).xyz);
    if (FRESH_HISTORY) {
        // What the blend below gives with no history (frames = 0, weight 1).
        out_ratio = ratio;
        out_lind = lind;
        out_meta = vec4(q.depth, min(1.0, frame.history_cap), oct_encode(n_world));
        out_moments = vec4(luma(ratio) * luma(ratio), -1.0, 0.0, 0.0);
        return;
    }
    vec3 p = view_position(q.uv, q.depth);
    vec4 clip = frame.reproject * vec4(p, 1.0);
    float frames = 0.0;
    vec4 old_ratio = ratio;
    vec4 old_lind = lind;
    float old_m2 = luma(ratio) * luma(ratio);
    // Perspective: clip.w is the point's depth in the previous view (> 0 in front of it).
    if (frame.history_frames > 0 && clip.w > frame.camera_near) {
        vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
        // The point in the history's texels, whose centres are at integers: texel t's
        // centre is at pixel t + 0.5, at half resolution pixel 2t + 0.5 (the pixel it
        // stands for).
        vec2 at = (uv * frame.viewport_size - 0.5) * (HALF_RESOLUTION ? 0.5 : 1.0);
        ivec2 base = ivec2(floor(at));
        vec2 f = at - vec2(base);
        // The same surface: its depth within 2 % (and the depth change over the pixels
        // between the point and a tap's own pixel: up to two, four at half resolution),
        // its normal within 25 degrees.
        float slope = texelFetch(view_depth, q.px, 0).g;
        float depth_tolerance = 0.02 * clip.w + 2.0 * (HALF_RESOLUTION ? 4.0 : 2.0) * slope;
        // Bilinear: the four texels around the point, each weighted by its share of the
        // point's footprint and kept only where it saw the same surface (a tap on
        // another surface, across a silhouette, would bleed that surface in). The
        // nearest texel alone drops each sub-pixel step of the view, and the history
        // trails a slowly turning view (tests/temporal.rs).
        vec4 sum_ratio = vec4(0.0), sum_lind = vec4(0.0);
        float sum_m2 = 0.0, sum_w = 0.0, min_frames = 1e9;
        for (int k = 0; k < 4; ++k) {
            ivec2 o = ivec2(k & 1, k >> 1);
            ivec2 tap = base + o;
            float w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
            if (w <= 0.0 || !is_written_texel(tap)) continue;
            vec4 meta = texelFetch(history_meta, tap, 0);
            bool same_depth = abs(meta.x - clip.w) <= depth_tolerance;
            bool same_normal = dot(oct_decode(meta.zw), n_world) > 0.9;
            if (meta.y <= 0.0 || !same_depth || !same_normal) continue;
            sum_w += w;
            min_frames = min(min_frames, meta.y);
            sum_ratio += w * texelFetch(history_ratio, tap, 0);
            if (HAS_INDIRECT) sum_lind += w * texelFetch(history_lind, tap, 0);
            sum_m2 += w * texelFetch(history_moments, tap, 0).x;
        }
        // Under a tenth of the footprint on the same surface (the corner of a
        // silhouette): too little to lean on; the history restarts. Above it the sum
        // of weights is at least 0.1, the division safe. The shortest history of the
        // taps kept: a longer one would weight the blend as if all of them had it.
        if (sum_w >= 0.1) {
            float inv = 1.0 / sum_w;
            frames = min_frames;
            old_ratio = sum_ratio * inv;
            if (HAS_INDIRECT) old_lind = sum_lind * inv;
            old_m2 = sum_m2 * inv;
        }
    }
    // Variance clipping (Salvi, "An excursion in temporal supersampling", GDC 2016; the
    // view moved, a resting view returned above): the history may not leave the box of
    // mean +- one standard deviation of this frame's 3x3 neighbourhood on the same
    // surface, and where it does it is moved towards the mean along the line to it (a
    // clip, not a per-channel clamp, which would change its hue). The min/max of nine
    // noisy 8-sample ratios spans about 1.5 standard deviations either side of their
    // mean: a box so wide kept stale histories (ghosts).
    vec4 m1_ratio = vec4(0.0), m2_ratio = vec4(0.0), m1_lind = vec4(0.0), m2_lind = vec4(0.0);
    float n = 0.0;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 o = t + ivec2(dx, dy);
            if (!is_written_texel(o)) continue;
            float d = texelFetch(view_depth, geometry_pixel(o), 0).r;
            if (abs(d - q.depth) > 0.05 * q.depth) continue;
            vec4 r = (dx == 0 && dy == 0) ? ratio : texelFetch(current_ratio, o, 0);
            m1_ratio += r;
            m2_ratio += r * r;
            if (HAS_INDIRECT) {
                vec4 l = (dx == 0 && dy == 0) ? lind : texelFetch(current_lind, o, 0);
                m1_lind += l;
                m2_lind += l * l;
            }
            n += 1.0;
        }
    }
    // n >= 1: the texel itself is always on its own surface.
    float inv_n = 1.0 / max(n, 1.0);
    // The clamp moves the history's mean; its spread is kept (the second moment moves
    // with the mean, E[l^2] - E[l]^2 unchanged), so that the variance the view comes to
    // rest with is the frames' and not the clip's. At most m (1 - m) for the new mean
    // m: the largest variance of a luminance in [0, 1] with that mean (Bhatia-Davis), so
    // that the second moment stays a mean of squares in [0, 1] (tests/extreme.rs).
    float old_spread = max(old_m2 - luma(old_ratio) * luma(old_ratio), 0.0);
    old_ratio = clip_to_box(old_ratio, m1_ratio * inv_n, m2_ratio * inv_n);
    if (HAS_INDIRECT) old_lind = clip_to_box(old_lind, m1_lind * inv_n, m2_lind * inv_n);
    float m = luma(old_ratio);
    old_m2 = min(old_spread, max(m * (1.0 - m), 0.0)) + m * m;
    // frames >= 0 and history_cap >= 1: the weight is in (0, 1].
    float weight = max(1.0 / (frames + 1.0), 1.0 / max(frame.history_cap, 1.0));
    out_ratio = mix(old_ratio, ratio, weight);
    out_lind = mix(old_lind, lind, weight);
    out_meta = vec4(q.depth, min(frames + 1.0, frame.history_cap), oct_encode(n_world));
    // While the view moves the blur is by geometry alone (variance unknown): a clamped
    // history is no mean of its frames, and its variance would tell the blur to keep
    // what the clamp left. The second moment goes on accumulating for the resting view.
    out_moments = vec4(second_moment(old_m2, weight, ratio), -1.0, 0.0, 0.0);
}
