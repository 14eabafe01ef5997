// The shaders compiled from this file, each with its #defines (build.rs):
// variant shadow_map.vert:
// variant shadow_map_masked.vert: MASKED

// Shadow-map pass: one cube face of one light per render pass; draw.flags.y is the view
// slot (6 * shadow slot + face).
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 0) out vec3 v_world_position;
layout(location = 1) flat out int v_slot;

#ifdef MASKED
// The cut-out's texture coordinates (alpha_mask.glsl).
layout(location = 2) in vec2 in_uv;
layout(location = 7) out vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    v_uv = in_uv;
#endif
    int view = int(draw.flags.y);
    vec4 world = draw.model * vec4(in_position, 1.0);
    v_world_position = world.xyz;
    v_slot = view / 6;
    gl_Position = frame.shadow_view_proj[view] * world;
}
