// Upsample pass (half_resolution): brings DO's (and the bounce's) half-sized images to
// full resolution, so that everything after them (the temporal pass, the blur, the
// accumulate pass) runs as at full resolution. Joint bilateral upsampling (Kopf et al.,
// SIGGRAPH 2007), as the half-size options of ASSAO and Godot's SSAO do it: each pixel
// blends the up to four half-sized texels around it (texel (x, y) was computed for
// pixel (2x, 2y)) by their bilinear weight times how well their pixel's depth and normal
// match its own, so that occlusion does not leak across depth edges.
//
// SOURCES (1 or 2) is defined by the wrapper: upsample.frag, upsample2.frag.
#include "frame.glsl"
#include "gbuffer.glsl"

layout(set = 1, binding = 0) uniform sampler2D normals;
layout(set = 1, binding = 1) uniform sampler2D half_a;
layout(location = 0) out vec4 out_a;
#if SOURCES == 2
layout(set = 1, binding = 2) uniform sampler2D half_b;
layout(location = 1) out vec4 out_b;
#endif

// Relative depth difference at which a texel's weight falls to 1/e: 2 % of the depth,
// the temporal pass's disocclusion tolerance. Exponent of the normal weight: a texel on
// a surface turned 30 degrees away keeps a third of its weight.
const float DEPTH_TOLERANCE = 0.02;
const float NORMAL_POWER = 8.0;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 here = texelFetch(normals, px, 0);
    float depth = depth_of(here);
    // The texels written at half resolution: those standing for the visible pixels and
    // the one before the first (FrameImages::half_visible_rect; is_written_texel).
    ivec2 lo = ivec2(frame.guard_band >> 1);
    ivec2 hi = (ivec2(frame.viewport_size) - frame.guard_band - 1) >> 1;
    // Texels whose pixels bracket px: one texel where px is even, two where it is odd.
    ivec2 t0 = px >> 1;
    ivec2 t1 = t0 + (px & 1);
    vec4 sum_a = vec4(0.0);
#if SOURCES == 2
    vec4 sum_b = vec4(0.0);
#endif
    float total = 0.0;
    // The best-matching texel, for a pixel that none matches (a surface thin enough to
    // fall between the texels' pixels): nearest-depth upsampling.
    float best = -1.0;
    ivec2 best_texel = clamp(t0, lo, hi);
    for (int k = 0; k < 4; ++k) {
        ivec2 t = clamp(ivec2((k & 1) == 0 ? t0.x : t1.x, (k & 2) == 0 ? t0.y : t1.y), lo, hi);
        vec4 there = texelFetch(normals, t * 2, 0);
        float match;
        if (depth == 0.0 || depth_of(there) == 0.0) {
            // The background (depth 0 in the normal target) matches only itself.
            match = depth == depth_of(there) ? 1.0 : 0.0;
        } else {
            // depth > 0 here: the division is safe.
            float relative = abs(depth_of(there) - depth) / (DEPTH_TOLERANCE * depth);
            match = exp(-relative) * pow(max(dot(here.xyz, there.xyz), 0.0), NORMAL_POWER);
        }
        if (match > best) {
            best = match;
            best_texel = t;
        }
        // Each of the four corners carries a quarter of the bilinear weight (a corner
        // repeated where px is even counts again, as in a bilinear fetch).
        total += match;
        sum_a += match * texelFetch(half_a, t, 0);
#if SOURCES == 2
        sum_b += match * texelFetch(half_b, t, 0);
#endif
    }
    // Below 1e-3 (every corner at least ~7 tolerances away in depth) the blend would
    // be a few texels' round-off: the best corner alone stands in.
    if (total > 1e-3) {
        out_a = sum_a / total;
#if SOURCES == 2
        out_b = sum_b / total;
#endif
    } else {
        out_a = texelFetch(half_a, best_texel, 0);
#if SOURCES == 2
        out_b = texelFetch(half_b, best_texel, 0);
#endif
    }
}
