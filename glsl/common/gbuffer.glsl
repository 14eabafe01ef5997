// The G-buffer as the screen-space passes read it: the prologue each of them starts
// with (the pixel, its depth, its point and normal), the codec of the normal target's
// w, and the set-up of the sampling kernels.
#ifndef GBUFFER_GLSL
#define GBUFFER_GLSL
#include "frame.glsl"
#include "tangent.glsl"

// A pass writing a half-sized image (half_resolution: DO and the bounce): its texel
// (x, y) stands for the frame's pixel (2x, 2y), whose G-buffer data it reads.
layout(constant_id = 12) const bool HALF_RESOLUTION = false;

// The frame's pixel whose G-buffer data texel t of the pass's images stands for.
ivec2 geometry_pixel(ivec2 t) {
    return HALF_RESOLUTION ? t * 2 : t;
}

// The first and last texel of a half-sized image that passes write: those standing for
// the visible pixels and the one before the first (FrameImages::half_visible_rect).
ivec2 first_half_texel() { return ivec2(frame.guard_band >> 1); }
ivec2 last_half_texel() { return (ivec2(frame.viewport_size) - frame.guard_band - 1) >> 1; }

// Whether texel t of the pass's images was written: the visible pixels, or at half
// resolution the texels between first_half_texel and last_half_texel.
bool is_written_texel(ivec2 t) {
    if (!HALF_RESOLUTION) return is_visible_pixel(t);
    return all(greaterThanEqual(t, first_half_texel())) && all(lessThanEqual(t, last_half_texel()));
}

// The pixel a fragment stands for (under gl_FragCoord, or its block's first at half
// resolution), its texel centre and its linear view depth; `out_px` is the texel written.
struct Pixel {
    ivec2 px;
    ivec2 out_px;
    vec2 uv;
    float depth;
};

Pixel current_pixel(sampler2D view_depth) {
    Pixel q;
    q.out_px = ivec2(gl_FragCoord.xy);
    q.px = geometry_pixel(q.out_px);
    q.uv = pixel_uv(q.px);
    q.depth = texelFetch(view_depth, q.px, 0).r;
    return q;
}

// The normal target's w: the linear depth again, at half precision (the blurs and the
// bounce read normal and depth in one fetch), negative where the surface sends no
// indirect light (the per-object bounce flag of equation 3), 0 for the background.
float encode_normal_w(float depth, bool sends_indirect) {
    // Beyond 65504, the largest finite half, the conversion gives Inf, and a blur weight
    // would divide Inf by Inf: clamp to it. Surfaces that far then compare as one depth
    // in the blurs and the upsample, which read this copy; the occluder tests read the
    // full-precision view depth.
    float d = min(depth, 65504.0);
    return sends_indirect ? d : -d;
}

float depth_of(vec4 normal_texel) {
    return abs(normal_texel.w);
}

bool sends_indirect(vec4 normal_texel) {
    return normal_texel.w > 0.0;
}

// What the DO-like kernels (DO, SSAO, the bounce) set up before their sample loop: the
// tangent frame of the normal, the pixel's place in the interleaved M x M tile, the
// sample count N and the radius r_max.
struct Kernel {
    mat3 frame_n;
    ivec2 tile_px;
    int count;
    float radius;
};

Kernel kernel_at(ivec2 px, vec3 n) {
    Kernel k;
    k.frame_n = tangent_frame(n);
    // Counted from the visible image's corner: the pattern does not move with the guard
    // band (the kernels run on visible pixels only, so the difference is never negative).
    // At half resolution the pattern is laid over the half-sized texels, so that
    // neighbouring texels still take different directions (over the full-resolution
    // pixels, whose rows and columns are even, a 2 x 2 or 4 x 4 tile would repeat one
    // direction set); its first texel holds the first visible pixel or the one before.
    if (HALF_RESOLUTION) k.tile_px = ((px >> 1) - (frame.guard_band >> 1)) % int(frame.tile);
    else k.tile_px = (px - frame.guard_band) % int(frame.tile);
    k.count = int(frame.sample_count);
    k.radius = frame.r_max;
    return k;
}

// Sample i of the kernel's pattern: (lambda_i w_i, lambda_i) in the tangent frame. Under
// temporal accumulation the array is this frame's (the sample_pattern pass uploads it:
// each stratum's lattice continued, the same for every pixel, so it is made once on the
// host rather than per pixel and sample here).
vec4 kernel_sample(sampler2DArray directions, Kernel k, int i) {
    return texelFetch(directions, ivec3(k.tile_px, i), 0);
}

#endif
