#version 450
// Example pass between DO and the blur (docs/design/architecture.md, "Adding a pass",
// tests/graph.rs): the DO ratio halved wherever a surface was drawn. It reads two images
// (the ratio, at its own size, and the G-buffer's albedo, whose alpha is the coverage
// mask) and writes one at the ratio's size, which the blur then reads.
#include "frame.glsl"

layout(set = 1, binding = 0) uniform sampler2D do_ratio;
layout(set = 1, binding = 1) uniform sampler2D albedo;

layout(location = 0) out vec4 out_ratio;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    // A half-sized ratio's texel (x, y) is pixel (2x, 2y) of the G-buffer.
    bool half_sized = textureSize(do_ratio, 0).x < textureSize(albedo, 0).x;
    ivec2 pixel = half_sized ? 2 * texel : texel;
    bool covered = texelFetch(albedo, pixel, 0).a > 0.5;
    out_ratio = texelFetch(do_ratio, texel, 0) * (covered ? 0.5 : 1.0);
}
