#version 450
// G-buffer and back-face passes: object space to view space.
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_tangent;

layout(location = 0) out vec3 v_view_position;
layout(location = 1) out vec3 v_view_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out vec4 v_view_tangent; // w: the bitangent's sign; zero: none

void main() {
    mat4 model_view = frame.view * draw.model;
    vec4 p = model_view * vec4(in_position, 1.0);
    v_view_position = p.xyz;
    // The scene loader rejects zero scales, so the matrix is invertible.
    v_view_normal = transpose(inverse(mat3(model_view))) * in_normal;
    v_uv = in_uv;
    // Tangents lie in the surface: they turn with the model-view matrix itself.
    v_view_tangent = vec4(mat3(model_view) * in_tangent.xyz, in_tangent.w);
    gl_Position = frame.proj * p;
}
