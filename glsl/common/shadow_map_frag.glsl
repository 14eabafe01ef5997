// The shaders compiled from this file, each with its #defines (build.rs):
// variant shadow_map.frag:
// variant shadow_map_masked.frag: MASKED

// Shadow-map pass (report 2.1 step 9): the distance to the light over the light's range,
// written as depth, so that the depth test keeps the nearest surface and the stored value
// is linear in distance (one bias serves every distance).
#include "frame.glsl"

layout(location = 0) in vec3 v_world_position;
layout(location = 1) flat in int v_slot;

#ifdef MASKED
#include "alpha_mask.glsl"
layout(location = 7) in vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    alpha_test(v_uv);
#endif
    float d = length(v_world_position - frame.shadow_light[v_slot].xyz);
    gl_FragDepth = clamp(d / frame.shadow_range, 0.0, 1.0);
}
