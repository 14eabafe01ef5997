// Joint bilateral upsampling (Kopf et al., SIGGRAPH 2007) of half-sized images, as the
// half-size options of ASSAO and Godot's SSAO do it: a full-resolution pixel blends the
// up to four half-sized texels around it (texel (x, y) was computed for pixel (2x, 2y))
// by their bilinear weight times how well their pixel's depth and normal match its own,
// so that what a quarter of the pixels computed does not leak across depth edges. Used
// by the upsample pass and by the accumulate pass, which upsamples as it sums.
#ifndef BILATERAL_GLSL
#define BILATERAL_GLSL
#include "frame.glsl"
#include "gbuffer.glsl"

// Relative depth difference at which a texel's weight falls to 1/e: 2 % of the depth,
// the temporal pass's disocclusion tolerance.
const float UPSAMPLE_DEPTH_TOLERANCE = 0.02;

// The normal weight, max(c, 0)^8 for the cosine c between the normals (a texel on a
// surface turned 30 degrees away keeps a third of its weight), by three squarings:
// pow() is a log and an exp per lane on lavapipe, and each pixel takes four.
float normal_match(float c) {
    float m = max(c, 0.0);
    m *= m;
    m *= m;
    return m * m;
}

// The four texels a pixel blends and their weights (summing to 1).
struct UpsampleTaps {
    ivec2 texel[4];
    vec4 weight;
};

UpsampleTaps upsample_taps(sampler2D normals, ivec2 px) {
    vec4 here = texelFetch(normals, px, 0);
    float depth = depth_of(here);
    // The texels written at half resolution (gbuffer.glsl).
    ivec2 lo = first_half_texel();
    ivec2 hi = last_half_texel();
    // Texels whose pixels bracket px: one texel where px is even, two where it is odd.
    // Each of the four corners carries a quarter of the bilinear weight (a corner
    // repeated where px is even counts again, as in a bilinear fetch).
    ivec2 t0 = px >> 1;
    ivec2 t1 = t0 + (px & 1);
    UpsampleTaps taps;
    float total = 0.0;
    // The best-matching texel, for a pixel that none matches (a surface thin enough to
    // fall between the texels' pixels): nearest-depth upsampling.
    float best = -1.0;
    int best_k = 0;
    for (int k = 0; k < 4; ++k) {
        ivec2 t = clamp(ivec2((k & 1) == 0 ? t0.x : t1.x, (k & 2) == 0 ? t0.y : t1.y), lo, hi);
        taps.texel[k] = t;
        vec4 there = texelFetch(normals, t * 2, 0);
        float match;
        if (depth == 0.0 || depth_of(there) == 0.0) {
            // The background (depth 0 in the normal target) matches only itself.
            match = depth == depth_of(there) ? 1.0 : 0.0;
        } else {
            // depth > 0 here: the division is safe.
            float relative = abs(depth_of(there) - depth) / (UPSAMPLE_DEPTH_TOLERANCE * depth);
            match = exp(-relative) * normal_match(dot(here.xyz, there.xyz));
        }
        if (match > best) {
            best = match;
            best_k = k;
        }
        taps.weight[k] = match;
        total += match;
    }
    // Below 1e-3 (every corner at least ~7 tolerances away in depth) the blend would be
    // a few texels' round-off: the best corner alone stands in.
    if (total > 1e-3) {
        taps.weight /= total;
    } else {
        taps.weight = vec4(0.0);
        taps.weight[best_k] = 1.0;
    }
    return taps;
}

vec4 upsampled(sampler2D half_image, UpsampleTaps taps) {
    vec4 sum = vec4(0.0);
    for (int k = 0; k < 4; ++k) sum += taps.weight[k] * texelFetch(half_image, taps.texel[k], 0);
    return sum;
}

#endif
