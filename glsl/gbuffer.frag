#version 450
// G-buffer pass (report 2.1 step 1): linear depth, normal, albedo with the coverage
// mask of 2.2.1, material.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "draw.glsl"

layout(set = 1, binding = 0) uniform sampler2D albedo_map;

layout(location = 0) in vec3 v_view_position;
layout(location = 1) in vec3 v_view_normal;
layout(location = 2) in vec2 v_uv;

layout(location = 0) out vec2 out_view_depth; // linear depth, its change across one pixel
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_material;

void main() {
    vec4 texel = texture(albedo_map, v_uv);
    // Cut-out textures: texels below half coverage are holes.
    if (texel.a < 0.5) discard;
    vec3 n = v_view_normal;
    // An interpolated normal can vanish between opposite vertex normals; fall back to the
    // face normal from screen derivatives so that no NaN reaches the buffer.
    if (dot(n, n) < 1e-24) n = cross(dFdx(v_view_position), dFdy(v_view_position));
    n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
    // fwidth: how much the depth changes from this pixel to the next, on this triangle.
    // The occluder test allows for it, so that a slanted plane seen at a grazing angle
    // does not occlude itself between pixel centres.
    out_view_depth = vec2(-v_view_position.z, fwidth(v_view_position.z));
    // w: the linear depth, negated where the surface sends no indirect light
    // (glsl/common/gbuffer.glsl); half precision, 1e-3 relative, is plenty for the blur
    // weights and the bounce.
    out_normal = vec4(n, encode_normal_w(-v_view_position.z, draw.flags.x > 0.5));
    // Alpha 1 marks a covered pixel (2.2.1); the clear value 0 marks the background.
    out_albedo = vec4(draw.albedo.rgb * texel.rgb, 1.0);
    out_material = draw.specular;
}
