// Per-light shadow factors (equation 4's refinement): the shadow passes write one
// channel per shadow-casting light; each light's own direct term is scaled by
// clamp(1 - shadow, 0, 1), so that one light's shadow never darkens another's light
// (the multi-light artefacts of the report's conclusion).
#ifndef SHADOW_GLSL
#define SHADOW_GLSL
#include "frame.glsl"

// True when the frame has shadow maps (set when the frame is built, not branched on).
layout(constant_id = 3) const bool HAS_SHADOWS = false;

// The shadow factors at px, one channel per shadow slot (fetched once for all lights).
vec4 shadow_factors_at(sampler2D shadow_factors, ivec2 px) {
    return HAS_SHADOWS ? texelFetch(shadow_factors, px, 0) : vec4(0.0);
}

// The fraction of light `j`'s direct term that reaches a pixel whose shadow factors
// (shadow_factors_at) are `factors`.
float light_unshadowed(vec4 factors, int j) {
    if (!HAS_SHADOWS) return 1.0;
    int slot = frame.lights[j].info.y;
    if (slot < 0) return 1.0;
    return clamp(1.0 - factors[slot], 0.0, 1.0);
}

// Cube-map face of direction d (from the light): +X -X +Y -Y +Z -Z = 0..5, the order of
// the face matrices. The major axis picks the face whose 90-degree frustum holds d.
int cube_face(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) return d.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return d.y >= 0.0 ? 2 : 3;
    return d.z >= 0.0 ? 4 : 5;
}

#endif
