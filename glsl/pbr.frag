#version 450
// PBR pass: the lighting pass reduced to L_pbr (no occlusion), for the PBR and SSAO
// modes, which need nothing else from it.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "color.glsl"
#include "shading.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
layout(set = 1, binding = 3) uniform sampler2D material;

layout(location = 0) out vec4 out_pbr;

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    vec2 uv = q.uv;
    float depth = q.depth;
    if (is_empty_depth(depth)) {
        out_pbr = vec4(safe_radiance(sky_radiance_direct(to_world_dir(view_ray(uv)))), 1.0);
        return;
    }
    vec4 m = texelFetch(material, px, 0);
    Surface s;
    s.p = view_position(uv, depth);
    s.n = texelFetch(normals, px, 0).xyz;
    s.v = -normalize(s.p);
    s.rho = texelFetch(albedo, px, 0).rgb;
    s.f0 = m.rgb;
    s.alpha = max(m.a, 0.02);
    out_pbr = vec4(safe_radiance(unoccluded_diffuse(s) + specular_radiance(s)), 1.0);
}
