// Per-draw push constants of the mesh passes (G-buffer, back-face, shadow map),
// mirrored by DrawPush in src/render/interface.rs.
#ifndef DRAW_GLSL
#define DRAW_GLSL

layout(push_constant) uniform DrawPush {
    mat4 model;        // object to world
    vec4 albedo;       // rgb: rho (linear), a: unused
    vec4 specular;     // rgb: F0, a: GGX roughness
    vec4 flags;        // x: 1 if the surface sends indirect light (equation 3), kept in albedo alpha; y: view slot (cube face)
    vec4 surface;      // x: alpha cutoff (0: alpha ignored); y: normal texture scale (0: none); z, w: metallic and roughness factors of a metallic-roughness texture (z < 0: none)
} draw;

#endif
