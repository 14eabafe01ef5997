#version 450
// G-buffer pass (report 2.1 step 1): linear depth, normal, albedo with the coverage
// mask of 2.2.1, material.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "draw.glsl"

layout(set = 1, binding = 0) uniform sampler2D albedo_map;
layout(set = 1, binding = 1) uniform sampler2D normal_map;             // tangent space, linear
layout(set = 1, binding = 2) uniform sampler2D metallic_roughness_map; // g: roughness, b: metalness

layout(location = 0) in vec3 v_view_position;
layout(location = 1) in vec3 v_view_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in vec4 v_view_tangent;

layout(location = 0) out vec2 out_view_depth; // linear depth, its change across one pixel
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_material;

void main() {
    vec4 texel = texture(albedo_map, v_uv);
    // Cut-outs (glTF MASK, OBJ textures with holes): texels below the cutoff are holes,
    // here and in every depth pass (alpha_mask.glsl). 0 for opaque materials.
    if (texel.a < draw.surface.x) discard;
    vec3 n = v_view_normal;
    // An interpolated normal can vanish between opposite vertex normals; fall back to the
    // face normal from screen derivatives so that no NaN reaches the buffer.
    if (dot(n, n) < 1e-24) n = cross(dFdx(v_view_position), dFdy(v_view_position));
    n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
    if (draw.surface.y > 0.0) {
        // The normal texture in the tangent frame (glTF: x along the tangent, y along the
        // bitangent sign * n x t, z along n), its xy scaled. The tangent is made
        // orthogonal to the interpolated normal; where it vanishes or lies along n (a
        // degenerate uv mapping), the vertex normal is kept.
        vec3 t = v_view_tangent.xyz - n * dot(n, v_view_tangent.xyz);
        if (dot(t, t) > 1e-12) {
            t = normalize(t);
            vec3 b = (v_view_tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
            vec3 m = texture(normal_map, v_uv).xyz * 2.0 - 1.0;
            m.xy *= draw.surface.y;
            vec3 mapped = t * m.x + b * m.y + n * m.z;
            // A texel of (0.5, 0.5, 0.5) or a scale that tips it past the plane has no
            // length or faces away: keep n there.
            if (dot(mapped, n) > 1e-4) n = normalize(mapped);
        }
    }
    vec3 albedo = draw.albedo.rgb * texel.rgb;
    vec4 material = draw.specular;
    if (draw.surface.z >= 0.0) {
        // glTF metallic-roughness per texel: albedo = base (1 - metallic), F0 = 0.04 mixed
        // towards the base by metallic, alpha = roughness^2 (perceptual), clamped as the
        // loader clamps a material's (0.02: no delta-like lobe).
        vec4 mr = texture(metallic_roughness_map, v_uv);
        float metallic = clamp(draw.surface.z * mr.b, 0.0, 1.0);
        float roughness = clamp(draw.surface.w * mr.g, 0.0, 1.0);
        material = vec4(mix(vec3(0.04), albedo, metallic), clamp(roughness * roughness, 0.02, 1.0));
        albedo *= 1.0 - metallic;
    }
    // fwidth: how much the depth changes from this pixel to the next, on this triangle.
    // The occluder test allows for it, so that a slanted plane seen at a grazing angle
    // does not occlude itself between pixel centres.
    out_view_depth = vec2(-v_view_position.z, fwidth(v_view_position.z));
    // w: the linear depth, negated where the surface sends no indirect light
    // (glsl/common/gbuffer.glsl); half precision, 1e-3 relative, is plenty for the blur
    // weights and the bounce.
    out_normal = vec4(n, encode_normal_w(-v_view_position.z, draw.flags.x > 0.5));
    // Alpha 1 marks a covered pixel (2.2.1); the clear value 0 marks the background.
    out_albedo = vec4(albedo, 1.0);
    out_material = material;
}
