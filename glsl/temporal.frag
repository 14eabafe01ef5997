#version 450
// Temporal accumulation (src/render/passes/temporal.rs): this frame's DO ratio and L_ind
// blended with last frame's, reprojected. Each pixel's history is where its surface
// point was in the previous frame's image (frame.reproject); it is dropped where that
// pixel showed another surface (its depth or normal differ: disocclusion), clamped to
// the range of this frame's 3x3 neighbourhood while the view moves (what the surface
// saw of the screen has changed: no ghost), and weighted 1/(n + 1) for a history of n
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
        vec2 at = uv * frame.viewport_size;
        ivec2 old_px = ivec2(floor(at));
        // The history texel nearest the point: at half resolution texel t stands for
        // pixel 2t, whose centre is at 2t + 0.5 (the pixel's own 2 x 2 block would
        // shift every lookup by half a pixel on average, a drift while the view moves).
        ivec2 old_t = HALF_RESOLUTION ? ivec2(floor(at * 0.5 + 0.25)) : old_px;
        if (is_visible_pixel(old_px) && is_written_texel(old_t)) {
            vec4 meta = texelFetch(history_meta, old_t, 0);
            // The same surface: its depth within 2 % (and the depth change over the
            // pixels between the point and the texel's own pixel: one, or three at half
            // resolution), its normal within 25 degrees.
            float slope = texelFetch(view_depth, q.px, 0).g;
            float pixels = HALF_RESOLUTION ? 3.0 : 1.0;
            bool same_depth = abs(meta.x - clip.w) <= 0.02 * clip.w + 2.0 * pixels * slope;
            bool same_normal = dot(oct_decode(meta.zw), n_world) > 0.9;
            if (meta.y > 0.0 && same_depth && same_normal) {
                frames = meta.y;
                old_ratio = texelFetch(history_ratio, old_t, 0);
                old_lind = texelFetch(history_lind, old_t, 0);
                old_m2 = texelFetch(history_moments, old_t, 0).x;
            }
        }
    }
    // Neighbourhood clamp (the view moved; a resting view returned above): the history
    // may not leave the range of this frame's 3x3 neighbourhood on the same surface.
    vec4 lo_ratio = ratio, hi_ratio = ratio, lo_lind = lind, hi_lind = lind;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 o = t + ivec2(dx, dy);
            if ((dx == 0 && dy == 0) || !is_written_texel(o)) continue;
            float d = texelFetch(view_depth, geometry_pixel(o), 0).r;
            if (abs(d - q.depth) > 0.05 * q.depth) continue;
            vec4 r = texelFetch(current_ratio, o, 0);
            lo_ratio = min(lo_ratio, r);
            hi_ratio = max(hi_ratio, r);
            if (HAS_INDIRECT) {
                vec4 l = texelFetch(current_lind, o, 0);
                lo_lind = min(lo_lind, l);
                hi_lind = max(hi_lind, l);
            }
        }
    }
    // The clamp moves the history's mean; its spread is kept (the second moment moves
    // with the mean, E[l^2] - E[l]^2 unchanged), so that the variance the view comes to
    // rest with is the frames' and not the clamp's. At most m (1 - m) for the new mean
    // m: the largest variance of a luminance in [0, 1] with that mean (Bhatia-Davis), so
    // that the second moment stays a mean of squares in [0, 1] (tests/extreme.rs).
    float old_spread = max(old_m2 - luma(old_ratio) * luma(old_ratio), 0.0);
    old_ratio = clamp(old_ratio, lo_ratio, hi_ratio);
    old_lind = clamp(old_lind, lo_lind, hi_lind);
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
