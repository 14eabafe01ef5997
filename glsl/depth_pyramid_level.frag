#version 450
// Depth pyramid, a coarser level (src/render/passes/depth_pyramid.rs): texel t of level
// k is one texel of its 2x2 block in level k - 1, SAO's rotated grid (McGuire, Mara and
// Luebke 2012): the block's texel (t.y & 1, t.x & 1), so that neighbouring blocks keep
// texels at different corners and a coarse level's texels sit, on average, at the
// centres of the pixels they stand for. Kept whole, never averaged: a mean of a near and
// a far depth would be a surface that is not there.

layout(set = 1, binding = 0) uniform sampler2D finer;

layout(location = 0) out vec4 out_depths; // front, its change per pixel, back, 0

void main() {
    ivec2 t = ivec2(gl_FragCoord.xy);
    // An odd size rounds down at each level: the block may reach past the finer level's
    // last texel, which it then keeps.
    ivec2 last = textureSize(finer, 0) - 1;
    ivec2 source = min(2 * t + ivec2(t.y & 1, t.x & 1), last);
    out_depths = texelFetch(finer, source, 0);
}
