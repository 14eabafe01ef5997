// World-space sky visibility (src/render/passes/sky_cameras.rs): the scene's depth seen
// from S x S directions over the whole sphere, one orthographic "sky camera" each, drawn
// once and kept. A point is open to the sky in a camera's direction d when nothing lies
// between it and the sky along d: its depth in that camera is at most the nearest
// depth stored there. The screen-space tests see only what the G-buffer and the wide
// view show; these see every occluder, at the sky cameras' resolution.
//
// The directions are the cell centres of an S x S octahedral map of the sphere (world
// +Y at its centre): a direction's nearest camera is its cell, found in a few
// operations, where a spherical Fibonacci set would need a search.
#ifndef SKY_CAMERAS_GLSL
#define SKY_CAMERAS_GLSL
#include "frame.glsl"

// The frame has the sky cameras (set when the frame is built; the pass that reads them
// binds another image of the same type in their place when it has none).
layout(constant_id = 25) const bool SKY_VISIBILITY = false;

// Directions of the cosine-weighted sky visibility of AO and GTAO: N, DO's sample
// count, so that the baselines take the world-space far field with as many directions
// as DO does.
layout(constant_id = 26) const int SKY_DIRECTIONS = 8;

// The octahedral map: unit direction w to [0, 1]^2, world +Y at the centre, -Y at the
// four corners.
vec2 octahedral_uv(vec3 w) {
    vec3 o = vec3(w.x, w.z, w.y) / (abs(w.x) + abs(w.y) + abs(w.z));
    vec2 e = o.xy;
    if (o.z < 0.0) {
        vec2 s = vec2(e.x >= 0.0 ? 1.0 : -1.0, e.y >= 0.0 ? 1.0 : -1.0);
        e = (1.0 - abs(e.yx)) * s;
    }
    return e * 0.5 + 0.5;
}

// Its inverse: the unit direction at uv.
vec3 octahedral_direction(vec2 uv) {
    vec2 e = uv * 2.0 - 1.0;
    vec3 o = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = max(-o.z, 0.0);
    o.x += o.x >= 0.0 ? -t : t;
    o.y += o.y >= 0.0 ? -t : t;
    o = normalize(o);
    return vec3(o.x, o.z, o.y);
}

// The direction sky camera k looks from (towards the sky): its cell's centre.
vec3 sky_camera_direction(int k) {
    int side = int(frame.sky_camera_side);
    ivec2 cell = ivec2(k % side, k / side);
    return octahedral_direction((vec2(cell) + 0.5) / frame.sky_camera_side);
}

// An orthonormal basis (t, b) across unit d, continuous but at d.z = -1 (Duff et al.
// 2017, "Building an orthonormal basis, revisited"): each camera's image axes, the same
// in the pass that draws it and in every lookup.
void sky_camera_axes(vec3 d, out vec3 t, out vec3 b) {
    float s = d.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + d.z);
    float c = d.x * d.y * a;
    t = vec3(1.0 + s * d.x * d.x * a, s * c, -s * d.x);
    b = vec3(c, s + d.y * d.y * a, -d.y);
}

// World point p in camera d: xy in [-1, 1]^2 across the scene's bounding sphere
// (sky_sphere: centre, radius), z its depth in [0, 1] from the sphere's sky side.
vec3 sky_camera_ndc(vec3 d, vec3 p) {
    vec3 t, b;
    sky_camera_axes(d, t, b);
    vec3 q = p - frame.sky_sphere.xyz;
    float inv_r = 1.0 / frame.sky_sphere.w;
    return vec3(dot(q, t) * inv_r, dot(q, b) * inv_r, 0.5 - 0.5 * dot(q, d) * inv_r);
}

// A hash of two integers to [0, 1) (PCG-style mixing): per-sample jitter.
vec2 sky_hash2(uint a, uint b) {
    uint h = a * 747796405u + b * 2891336453u + frame.noise_seed;
    h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
    h = (h >> 22u) ^ h;
    uint g = h * 1664525u + 1013904223u;
    return vec2(h & 0xffffu, g >> 16u) * (1.0 / 65536.0);
}

// Whether world point p (on a surface of unit normal n) is open to the sky in unit
// direction w: the test of the sky camera whose cell holds w moved by `jitter` (two
// numbers in [0, 1)) of a cell, so that the cameras around w are chosen in proportion
// to their nearness and the snap to a camera's direction averages out (a fixed nearest
// camera shifted every window's edge by up to half a cell). (A camera below P's tangent
// plane sees P's own surface from behind; testing the nearest camera instead where the
// jittered one lay there changed the window-lit room's FLIP by less than 0.001 and cost
// a second decode per tap: not done.)
// The point moves off its surface along n by sky_camera_offset (the texel's world size
// times 1.5, as the shadow lookup's normal offset) and the depth comparison tolerates
// one texel's depth (a surface at 45 degrees to the camera changes that much across a
// texel): together they keep a surface from occluding itself between texel centres.
float sky_camera_test(sampler2DArray sky_depths, vec3 p, vec3 n, vec3 w, vec2 jitter, out vec3 d, out float gap) {
    float side = frame.sky_camera_side;
    vec2 at = octahedral_uv(w) * side;
    ivec2 cell = clamp(ivec2(at + jitter - 0.5), ivec2(0), ivec2(side - 1.0));
    d = octahedral_direction((vec2(cell) + 0.5) / side);
    vec3 c = sky_camera_ndc(d, p + n * frame.sky_camera_offset);
    float texels = frame.sky_camera_texels;
    ivec2 texel = clamp(ivec2((c.xy * 0.5 + 0.5) * texels), ivec2(0), ivec2(texels - 1.0));
    float nearest = texelFetch(sky_depths, ivec3(texel, cell.y * int(side) + cell.x), 0).r;
    // How far along d from the lifted point the surface nearest the sky lies (world
    // units; the depths are in units of the sphere's diameter).
    gap = (c.z - nearest) * 2.0 * frame.sky_sphere.w;
    return c.z <= nearest + frame.sky_camera_depth_bias ? 1.0 : 0.0;
}

// The same test alone.
float sky_camera_open(sampler2DArray sky_depths, vec3 p, vec3 n, vec3 w, vec2 jitter) {
    vec3 d;
    float gap;
    return sky_camera_test(sky_depths, p, n, w, jitter, d, gap);
}

// The cosine-weighted sky visibility of world point p with unit normal n, over `count`
// directions about n (stratified in cos^2 theta and spread in azimuth by the golden
// angle, turned per pixel `px`): the world-space factor an engine multiplies its
// screen-space AO by (AO and GTAO modes).
float sky_visibility_cosine(sampler2DArray sky_depths, vec3 p, vec3 n, ivec2 px, int count) {
    vec3 t, b;
    sky_camera_axes(n, t, b);
    vec2 r = sky_hash2(uint(px.x), uint(px.y));
    float open = 0.0;
    for (int j = 0; j < count; ++j) {
        // Cosine-distributed: sin^2 theta uniform in each stratum.
        float u = (float(j) + r.x) / float(count);
        float phi = TAU * (float(j) * 0.618033988749895 + r.y);
        float sin_t = sqrt(u);
        vec3 w = t * (cos(phi) * sin_t) + b * (sin(phi) * sin_t) + n * sqrt(max(1.0 - u, 0.0));
        open += sky_camera_open(sky_depths, p, n, w, sky_hash2(uint(px.x) * 64u + uint(j), uint(px.y)));
    }
    return open / float(count);
}

#endif
