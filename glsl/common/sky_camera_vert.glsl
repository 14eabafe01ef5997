// The shaders compiled from this file, each with its #defines (build.rs):
// variant sky_camera.vert:
// variant sky_camera_masked.vert: MASKED

// Sky-camera pass: one orthographic view of the scene per render pass, from the
// direction of sky camera draw.flags.y (glsl/common/sky_cameras.glsl), framing the
// scene's bounding sphere. An orthographic depth is linear: the fixed-function depth
// is the stored value, and no fragment shader runs.
#include "frame.glsl"
#include "draw.glsl"
#include "sky_cameras.glsl"

layout(location = 0) in vec3 in_position;

#ifdef MASKED
// The cut-out's texture coordinates (alpha_mask.glsl).
layout(location = 2) in vec2 in_uv;
layout(location = 7) out vec2 v_uv;
#endif

void main() {
#ifdef MASKED
    v_uv = in_uv;
#endif
    vec3 d = sky_camera_direction(int(draw.flags.y));
    vec3 world = (draw.model * vec4(in_position, 1.0)).xyz;
    gl_Position = vec4(sky_camera_ndc(d, world), 1.0);
}
