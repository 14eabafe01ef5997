// Keeping radiance representable.
#ifndef COLOR_GLSL
#define COLOR_GLSL

// Radiance targets are RGBA16F, whose largest finite value is 65504. Brighter values
// (a light of 1e6 W/sr a hair's breadth from a wall) saturate here instead of turning
// into Inf; NaN, which only a broken input could produce, becomes 0, and negative values
// (impossible physically) are removed too.
const float MAX_RADIANCE = 65000.0;

vec3 safe_radiance(vec3 v) {
    bvec3 bad = isnan(v);
    v = vec3(bad.x ? 0.0 : v.x, bad.y ? 0.0 : v.y, bad.z ? 0.0 : v.z);
    return clamp(v, vec3(0.0), vec3(MAX_RADIANCE));
}

float safe_unit(float v) { return isnan(v) ? 0.0 : clamp(v, 0.0, 1.0); }

// Rec. 709 luminance of linear RGB (the weights sum to 1: a value in [0, 1]^3 has a
// luminance in [0, 1]).
float luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

#endif
