// Point lights: direction and inverse-square falloff.
#ifndef LIGHTS_GLSL
#define LIGHTS_GLSL
#include "frame.glsl"

// The scene's light count, at most MAX_LIGHTS, on or off (toggling one needs no new
// pipeline: light_on masks those past the frame's light_count). A constant bound, not
// the frame's count, so that the light loops can unroll and what each light needs has a
// fixed place: with the frame's count as the bound the DO pass cost 10-20 % more (its
// per-light absorb weights are then indexed per light, which lavapipe most likely keeps
// in memory; its code was not inspected).
layout(constant_id = 9) const int LIGHT_SLOTS = MAX_LIGHTS;

// Whether light slot j is on in this frame.
bool light_on(int j) { return j < frame.light_count; }

// Unit direction from view-space p to light i, and the irradiance factor I / d^2 it
// delivers to a surface facing it. d is kept above occlusion.y (1e-4 of the scene's
// size): a light lying on a surface gives a large but finite value, not Inf.
vec3 light_direction(int i, vec3 p, out vec3 irradiance_normal) {
    vec3 to_light = frame.lights[i].position_view.xyz - p;
    float d2 = max(dot(to_light, to_light), frame.min_light_distance * frame.min_light_distance);
    irradiance_normal = frame.lights[i].intensity.rgb / d2;
    float len = sqrt(dot(to_light, to_light));
    return len > 0.0 ? to_light / len : vec3(0.0, 0.0, 1.0);
}

#endif
