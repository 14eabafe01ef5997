#version 450
// Example post pass (docs/design/architecture.md, "Adding a pass", tests/graph.rs): the Rec. 709 luminance of
// the frame's radiance. It reads one image and writes a new one, the shape of any
// post-processing pass added after accumulate.
#include "frame.glsl"

layout(set = 1, binding = 0) uniform sampler2D radiance;

layout(location = 0) out vec4 out_luminance;

void main() {
    vec3 c = texelFetch(radiance, ivec2(gl_FragCoord.xy), 0).rgb;
    out_luminance = vec4(dot(c, vec3(0.2126, 0.7152, 0.0722)), 0.0, 0.0, 1.0);
}
