#version 450
// SSAO pass (report 1.1, Shanmugam & Arikan 2007): the occlusion of equation 1,
//   fColor = (1 - occlusion) * colorResponse.
// Neighbour pixels within r_far of P are occluders, each standing for a small sphere
// of radius r = r_far / sqrt(N) (N spheres tile the sampled disc). A sphere C occludes
// the solid angle of its cap, weighted by the cosine to the normal:
//   A(C) = 2 pi (1 - cos(asin(r / |PC|))) * max(n . PC/|PC|, 0).
// The view-direction trick: every occluder is pushed away from the eye by a small
// offset, so that neighbours on the same plane drop below P's tangent plane.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "tangent.glsl"
#include "sky_cameras.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2DArray sample_directions;
// The sky cameras (AO mode, when the frame has them; SKY_VISIBILITY): the occlusion then
// also holds what they hide of the sky. Without them another array stands in, unread.
layout(set = 1, binding = 3) uniform sampler2DArray sky_depths;

layout(location = 0) out float out_occlusion;

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    vec2 uv = q.uv;
    float depth = q.depth;
    if (is_empty_depth(depth)) {
        out_occlusion = 0.0;
        return;
    }
    vec3 n = texelFetch(normals, px, 0).xyz;
    vec3 p = view_position(uv, depth);
    Kernel kernel = kernel_at(px, n);
    mat3 frame_n = kernel.frame_n;
    ivec2 tile_px = kernel.tile_px;
    int count = kernel.count;
    float r_far = kernel.radius;
    float r_sphere = r_far / sqrt(float(count));
    float offset = frame.ssao_offset;
    float occlusion = 0.0;
    for (int i = 0; i < count; ++i) {
        vec4 s = texelFetch(sample_directions, ivec3(tile_px, i), 0);
        // The hemisphere sample's tangential part picks a neighbour within r_far. The
        // pattern's directions are cosine-distributed (samples.rs); equation 1's kernel
        // is the report's, uniform in solid angle: the same stratum's direction there has
        // cos(theta_u) = cos^2(theta) (sin^2 uniform maps to cos uniform), and the same
        // azimuth. s.w = lambda >= 0.05 (samples.rs MIN_STEP).
        vec3 w = s.xyz / s.w;
        float cos_u = w.z * w.z;
        float sin_c = length(w.xy);
        vec2 tangential = sin_c > 1e-6 ? w.xy * (sqrt(max(1.0 - cos_u * cos_u, 0.0)) / sin_c) : vec2(0.0);
        vec3 q = p + frame_n * vec3(tangential * s.w, 0.0) * r_far;
        ivec2 qpx;
        if (!project_to_pixel(q, qpx)) continue;
        float qd = texelFetch(view_depth, qpx, 0).r;
        if (is_empty_depth(qd)) continue;
        vec3 c = view_position(pixel_uv(qpx), qd);
        // Range check of figure 3: only occluders within r_far of P count.
        if (abs(qd - depth) > r_far) continue;
        c += normalize(c) * offset;
        vec3 pc = c - p;
        float dist = length(pc);
        if (dist < 1e-6 * depth) continue;
        float sin_cap = min(r_sphere / dist, 1.0);
        float cap = TAU * (1.0 - sqrt(1.0 - sin_cap * sin_cap));
        occlusion += cap * max(dot(n, pc / dist), 0.0);
    }
    // The cosine-weighted hemisphere integrates to pi: full occlusion is pi.
    float visibility = 1.0 - clamp(occlusion / PI, 0.0, 1.0);
    if (SKY_VISIBILITY) {
        vec3 p_world = (frame.inv_view * vec4(p, 1.0)).xyz;
        visibility *= sky_visibility_cosine(sky_depths, p_world, to_world_dir(n), px, SKY_DIRECTIONS);
    }
    out_occlusion = 1.0 - visibility;
}
