#version 450
// Depth pyramid, its first level (src/render/passes/depth_pyramid.rs): what the occluder
// test reads at a pixel in one texel. The coarser levels are blitted from it. With
// PYRAMID_HALF_BASE the first level is half-sized: texel (x, y) holds pixel (2x, 2y).
#include "frame.glsl"
#include "occlusion.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D backface_depth;

layout(location = 0) out vec4 out_depths; // front, its change per pixel, back, 0

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy) << PYRAMID_BASE;
    vec2 front_slope = texelFetch(view_depth, px, 0).rg;
    // Without depth peeling the test never reads the back face.
    float back = USE_BACKFACE ? texelFetch(backface_depth, px, 0).r : frame.camera_far;
    out_depths = vec4(front_slope, back, 0.0);
}
