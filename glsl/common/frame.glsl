// The per-frame uniforms (set 0), mirrored by src/render/uniforms.rs (std140), and the
// camera maths every screen-space pass shares.
#ifndef FRAME_GLSL
#define FRAME_GLSL

#define MAX_LIGHTS 8
#define MAX_SHADOWED_LIGHTS 4
#define PI 3.14159265358979
#define TAU 6.28318530717959

struct PointLight {
    vec4 position_view;  // xyz: view space
    vec4 position_world; // xyz: world space
    vec4 intensity;      // rgb: W/sr
    ivec4 info;          // x: scene index, y: shadow slot or -1
};

layout(std140, set = 0, binding = 0) uniform FrameUniforms {
    mat4 view;
    mat4 proj;
    mat4 inv_view;
    mat4 inv_proj;
    vec4 viewport;    // width, height, 1/width, 1/height
    vec4 camera;      // near, far, tan(fov_y/2), aspect
    vec4 sky;         // rgb: constant radiance or map scale; a: mip level of one DO sample's solid angle
    vec4 sky_sh[9];   // irradiance of the sky, SH9, world space
    vec4 sampling;    // r_max, N, tile M, delta omega = 2 pi / N
    ivec4 counts;     // samplingPhi, samplingTheta, light count, points tested along each DO direction
    vec4 occlusion;   // SSAO view-direction offset, min light distance, A_s (equation 3), unused
    vec4 shadow;      // light range (distance stored as d / range), face size, bias_min, slope-bias scale
    ivec4 shadow_counts; // shadowed lights, K correction samples, unused, unused
    vec4 shadow_receiver; // normal offset of the lookup in shadow-map texels at the receiver, unused x3
    vec4 shadow_light[MAX_SHADOWED_LIGHTS];               // world position of each shadow slot's light
    mat4 shadow_view_proj[MAX_SHADOWED_LIGHTS * 6];       // cube faces +X -X +Y -Y +Z -Z per slot
    PointLight lights[MAX_LIGHTS];
} frame;

layout(set = 0, binding = 1) uniform sampler2D sky_map;

// True where the scene's sky is an equirectangular map (set per frame, not branched on).
layout(constant_id = 0) const bool SKY_IS_MAP = false;

float far_plane() { return frame.camera.y; }

// A view depth at or beyond the far plane marks a pixel without geometry: the G-buffer
// clears its depth to exactly `far`.
bool is_empty_depth(float d) { return d >= frame.camera.y; }

// Texel centre of the pixel at gl_FragCoord, in [0,1]^2.
vec2 pixel_uv(ivec2 px) { return (vec2(px) + 0.5) * frame.viewport.zw; }

// View-space position of the surface at `uv` with linear view depth `depth` (> 0).
// Vulkan NDC y points down while view-space y points up, hence the sign.
vec3 view_position(vec2 uv, float depth) {
    vec2 ndc = uv * 2.0 - 1.0;
    return vec3(ndc.x * frame.camera.z * frame.camera.w, -ndc.y * frame.camera.z, -1.0) * depth;
}

// Direction from the eye through `uv`, view space, unit length.
vec3 view_ray(vec2 uv) { return normalize(view_position(uv, 1.0)); }

// Projects view-space `p` to screen `uv`. False when `p` is behind the near plane or
// outside the frustum: report 2.2.3 counts such samples as visible.
// The inverse of view_position for a symmetric frustum, in a few operations instead of
// a matrix product (it runs once per sample).
bool project_to_screen(vec3 p, out vec2 uv) {
    uv = vec2(-1.0);
    if (-p.z < frame.camera.x) return false;
    float inv_depth = -1.0 / p.z;
    vec2 ndc = vec2(p.x / (frame.camera.z * frame.camera.w), -p.y / frame.camera.z) * inv_depth;
    uv = ndc * 0.5 + 0.5;
    return all(greaterThanEqual(uv, vec2(0.0))) && all(lessThan(uv, vec2(1.0)));
}

ivec2 uv_to_pixel(vec2 uv) {
    return clamp(ivec2(uv * frame.viewport.xy), ivec2(0), ivec2(frame.viewport.xy) - 1);
}

// World-space direction of a view-space direction.
vec3 to_world_dir(vec3 v) { return mat3(frame.inv_view) * v; }

#endif
