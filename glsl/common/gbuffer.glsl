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
    return sends_indirect ? depth : -depth;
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

// Temporal accumulation (src/render/passes/temporal.rs): every frame the pattern's
// elevations and azimuths move within their strata and its steps shift, so that frames
// together cover more directions. A constant: without it the pattern is the report's,
// to the bit.
layout(constant_id = 11) const bool TEMPORAL = false;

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

// Sample i of the kernel's pattern: (lambda_i w_i, lambda_i) in the tangent frame. With
// temporal accumulation (the tile's pattern is then a lattice in each stratum, with no
// turn of its own: samples.rs Spread::Lattice) cos(theta) and the azimuth move by this
// frame's offsets within their strata, and lambda_i within the pattern's range
// [0.05, 1) (a step of 0 would test P itself).
vec4 kernel_sample(sampler2DArray directions, Kernel k, int i) {
    vec4 s = texelFetch(directions, ivec3(k.tile_px, i), 0);
    if (TEMPORAL) {
        // The pattern's lambda_i >= 0.05 (samples.rs MIN_STEP): the division is safe.
        vec3 w = s.xyz / s.w;
        // Layer i lies in elevation stratum i / theta and azimuth stratum i % theta, each
        // drawn uniformly (sin^2(theta), cosine-weighted directions: samples.rs
        // elevation_cos, and the azimuth): where in its stratum the sample lies, moved by
        // the frame's offset, modulo the stratum. The strata, and so each direction's
        // weight pi / N, stay.
        int theta_n = max(frame.samples_theta, 1);
        float phi = float(frame.samples_phi);
        float stratum = float(i / theta_n);
        float u = clamp((1.0 - w.z * w.z) * phi - stratum, 0.0, 1.0);
        // sin^2 < 1 (the stratum's offset stays below 1): the root is real; max() keeps it
        // so against rounding.
        float cos_t = sqrt(max(1.0 - (stratum + fract(u + frame.pattern_elevation)) / phi, 0.0));
        float sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
        // atan(0, 0) is undefined: at the pole (no azimuth) any one will do.
        float len_xy = length(w.xy);
        float turn = len_xy > 1e-6 ? fract(atan(w.y, w.x) / TAU + 1.0) : 0.0;
        float sector = float(i % theta_n);
        float v = clamp(turn * float(theta_n) - sector, 0.0, 1.0);
        float azimuth = TAU * (sector + fract(v + frame.pattern_azimuth)) / float(theta_n);
        // The step moves within [0.05, 1), the pattern's range (samples.rs MIN_STEP), so
        // that it stays uniform there (a shift modulo 1 held at 0.05 put a twentieth of
        // the steps on 0.05).
        const float MIN_STEP = 0.05;
        float u_step = clamp((s.w - MIN_STEP) / (1.0 - MIN_STEP), 0.0, 1.0);
        float lambda = MIN_STEP + (1.0 - MIN_STEP) * fract(u_step + frame.pattern_jitter);
        s = vec4(vec3(vec2(cos(azimuth), sin(azimuth)) * sin_t, cos_t) * lambda, lambda);
    }
    return s;
}

#endif
