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
// The early returns stay: a branch-free version (with a branch-free project_to_screen)
// made the DO pass 3 % faster, but under it lavapipe 22.3's resident memory grew by 8 MB
// over the 10,000-frame soak (tests/soak.rs), against 0.3 MB with this one.
bool sample_occluded(sampler2D front_depth, sampler2D back_depth, vec3 s, out ivec2 px) {
    vec2 uv;
    px = ivec2(0);
    // Report 2.2.3: a sample outside the frustum has no surface point: visible.
    if (!project_to_screen(s, uv)) return false;
    px = uv_to_pixel(uv);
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

#endif
