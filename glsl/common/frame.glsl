// The per-frame uniforms (set 0), mirrored by src/render/interface.rs (std140), and the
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
    // Named members, packed by std140 exactly as the Rust struct of
    // src/render/interface.rs (build.rs checks every offset).
    vec2 viewport_size;      // width, height in pixels of the rendered frame (guard band included)
    vec2 inv_viewport_size;  // 1/width, 1/height
    float camera_near;
    float camera_far;
    float tan_half_fov;      // tan(fov_y / 2) of the rendered frame
    float aspect;            // width / height
    vec3 sky_radiance;       // constant radiance, or the map's scale (grey)
    float sky_lod;           // mip level of the sky map matching one DO sample's solid angle
    vec4 sky_sh[9];          // irradiance of the sky, SH9, world space
    float r_max;             // the sampling radius
    float sample_count;      // N
    float tile;              // side M of the interleaved M x M pattern
    float delta_omega;       // 2 pi / N
    int samples_phi;
    int samples_theta;
    int light_count;
    int direction_steps;     // points tested along each DO direction
    float ssao_offset;       // SSAO view-direction offset, scene units
    float min_light_distance; // a light nearer than this is treated as this far
    float bounce_area;       // A_s of equation 3 (the disc's pi r_max^2 / N, or the fixed one)
    float bounce_solid_angle; // 1: a sender stands for one sample's solid angle; 0: for A_s
    float shadow_range;      // distance stored in a shadow map as d / range
    float shadow_face_size;  // texels per cube-face side
    float shadow_bias_min;   // bias_min of 2.2.5
    float shadow_slope_scale; // scale of the slope-bias term
    int shadowed_lights;
    int shadow_samples;      // K of the DO shadow correction
    int guard_band;          // pixels of guard band on each side of the visible image
    int history_frames;      // frames since the history was last reset (0: it starts now)
    float shadow_normal_offset; // normal offset of the shadow lookup, in shadow-map texels
    float history_cap;       // frames blended per pixel at most (1: no accumulation)
    uint noise_seed;         // seeds per-pixel random numbers: the pattern's seed, and the frame when accumulating
    float bounce_cone_frames; // frames the bounce's cone narrows over: the cap at rest or on a fresh history, 1 while moving
    vec4 shadow_light[MAX_SHADOWED_LIGHTS];               // world position of each shadow slot's light
    mat4 shadow_view_proj[MAX_SHADOWED_LIGHTS * 6];       // cube faces +X -X +Y -Y +Z -Z per slot
    PointLight lights[MAX_LIGHTS];
    mat4 reproject;          // current view space to the previous frame's clip space
    float wide_tan_half_fov; // tan(fov_y / 2) of the wide view (0: none)
    float gtao_falloff_range; // GTAO: distance over which an occluder's weight falls to 0 at r_max
    float gtao_depth_scale;  // GTAO: 1 + the thin-occluder compensation, on depth differences
    float sky_camera_side;   // S: the sky cameras are the S x S cells of an octahedral map (sky_cameras.glsl)
    vec4 sky_sphere;         // xyz: world centre, w: radius of the sphere the sky cameras frame
    float sky_camera_texels; // texels per side of each sky camera's depth image
    float sky_camera_offset; // world distance a lookup moves off its surface along the normal
    float sky_camera_depth_bias; // depth tolerance of a lookup, in the cameras' depth units
} frame;

layout(set = 0, binding = 1) uniform sampler2D sky_map;

// True where the scene's sky is an equirectangular map (set per frame, not branched on).
layout(constant_id = 0) const bool SKY_IS_MAP = false;

float far_plane() { return frame.camera_far; }

// A view depth at or beyond the far plane marks a pixel without geometry: the G-buffer
// clears its depth to exactly `far`.
bool is_empty_depth(float d) { return d >= frame.camera_far; }

// Texel centre of the pixel at gl_FragCoord, in [0,1]^2.
vec2 pixel_uv(ivec2 px) { return (vec2(px) + 0.5) * frame.inv_viewport_size; }

// View-space position of the surface at `uv` with linear view depth `depth` (> 0).
// Vulkan NDC y points down while view-space y points up, hence the sign.
vec3 view_position(vec2 uv, float depth) {
    vec2 ndc = uv * 2.0 - 1.0;
    return vec3(ndc.x * frame.tan_half_fov * frame.aspect, -ndc.y * frame.tan_half_fov, -1.0) * depth;
}

// Direction from the eye through `uv`, view space, unit length.
vec3 view_ray(vec2 uv) { return normalize(view_position(uv, 1.0)); }

// Projects view-space `p` to the pixel it falls in. False when `p` is behind the near
// plane or outside the frustum: report 2.2.3 counts such samples as visible (`px` is
// then clamped to the image, never read as a surface). The inverse of view_position for
// a symmetric frustum, straight to pixel units (ndc * 0.5 + 0.5, times the size, folded
// into one scale and offset that the compiler hoists out of the sample loops): it runs
// for every tap, DO's 64 a pixel at the defaults.
bool project_to_pixel(vec3 p, out ivec2 px) {
    float depth = -p.z;
    vec2 half_size = 0.5 * frame.viewport_size;
    vec2 scale = half_size / vec2(frame.tan_half_fov * frame.aspect, -frame.tan_half_fov);
    // A point behind the eye would divide by depth <= 0: held at the near plane (the
    // result is then discarded by the test below).
    vec2 f = p.xy * scale / max(depth, frame.camera_near) + half_size;
    // Clamped before the conversion, so that a point far outside the frustum never
    // converts a float beyond int's range; inside it, f in [0, size) truncates to the
    // pixel unchanged.
    px = ivec2(clamp(f, vec2(0.0), frame.viewport_size - 1.0));
    return depth >= frame.camera_near && all(greaterThanEqual(f, vec2(0.0))) && all(lessThan(f, frame.viewport_size));
}

// Whether pixel px of a screen-sized image is in the visible part, which every pass but
// the G-buffer's writes (the guard band holds G-buffer data only).
bool is_visible_pixel(ivec2 px) {
    ivec2 lo = ivec2(frame.guard_band);
    ivec2 hi = ivec2(frame.viewport_size) - frame.guard_band;
    return all(greaterThanEqual(px, lo)) && all(lessThan(px, hi));
}

// World-space direction of a view-space direction.
vec3 to_world_dir(vec3 v) { return mat3(frame.inv_view) * v; }

#endif
