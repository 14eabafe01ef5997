// The temporal blend of a resting view (src/render/passes/temporal.rs): texel t's
// history, one frame longer. The temporal pass runs it at rest; where the DO pass writes
// the ratio alone (no bounce), the DO pass runs it instead as it writes the ratio
// (ssdo_resting.frag), and the temporal pass is left out of the resting frame: one
// full-screen pass and its barrier fewer per accumulated frame.
//
// The including shader defines HISTORY_BINDING, the first of the four set-1 bindings
// the history takes (its inputs are bound in order: passes/temporal.rs History).
#ifndef HISTORY_GLSL
#define HISTORY_GLSL
#include "color.glsl"
#include "frame.glsl"

layout(set = 1, binding = HISTORY_BINDING) uniform sampler2D history_ratio;
layout(set = 1, binding = HISTORY_BINDING + 1) uniform sampler2D history_lind;
layout(set = 1, binding = HISTORY_BINDING + 2) uniform sampler2D history_meta;
layout(set = 1, binding = HISTORY_BINDING + 3) uniform sampler2D history_moments;

// Fewer frames give too rough a variance to judge a neighbour by (SVGF's cut-off).
const float MIN_MOMENT_FRAMES = 4.0;

float luma(vec4 ratio) {
    return luminance(ratio.rgb);
}

// The second moment's running mean: this frame's luminance squared blended with
// `weight` into the history's.
float second_moment(float history, float weight, vec4 ratio) {
    float l = luma(ratio);
    return mix(history, l * l, weight);
}

// The variance of the mean over a history of `frames` frames (this one included after
// the blend): the one-frame variance E[l^2] - E[l]^2 over the frames blended (at least
// 0: the two terms round apart) divided by them, or -1 under MIN_MOMENT_FRAMES. Past the
// cap the blend is exponential and its variance is lower than this (w / (2 - w) of the
// one-frame variance against 1/n): the tolerance is then a little wider than the
// variance calls for, and the blur blurs a little more.
float variance_of_mean(float m2, float frames, vec4 mean) {
    float n = min(frames + 1.0, max(frame.history_cap, 1.0));
    float m1 = luma(mean);
    return n >= MIN_MOMENT_FRAMES ? max(m2 - m1 * m1, 0.0) / n : -1.0;
}

// What the blend writes: the accumulated ratio and L_ind, the history's meta (view
// depth, length, world normal) and the moments (temporal.frag's outputs, in order).
struct Blended {
    vec4 ratio;
    vec4 lind;
    vec4 meta;
    vec4 moments;
};

// Texel t at rest: its history is its own, the same surface seen the same way, so the
// blend neither reprojects, tests nor clamps. A length of 0 marks the background (a
// surface rejected in the last frame has a history of 1, that frame). Without
// `indirect` L_ind passes through as given.
Blended blend_at_rest(ivec2 t, vec4 ratio, vec4 lind, bool indirect) {
    Blended b;
    vec4 meta = texelFetch(history_meta, t, 0);
    float frames = meta.y;
    // frames >= 0 and history_cap >= 1: the weight is in (0, 1].
    float weight = max(1.0 / (frames + 1.0), 1.0 / max(frame.history_cap, 1.0));
    b.ratio = mix(texelFetch(history_ratio, t, 0), ratio, weight);
    b.lind = indirect ? mix(texelFetch(history_lind, t, 0), lind, weight) : lind;
    b.meta = frames > 0.0 ? vec4(meta.x, min(frames + 1.0, frame.history_cap), meta.zw) : meta;
    float m2 = second_moment(texelFetch(history_moments, t, 0).x, weight, ratio);
    b.moments = vec4(m2, variance_of_mean(m2, frames, b.ratio), 0.0, 0.0);
    return b;
}

#endif
