// Cut-outs in the depth passes (shadow maps, back faces, wide view, sky cameras): a
// texel of the albedo texture whose alpha lies below the material's cutoff is a hole, as
// in the G-buffer pass, so that a masked leaf casts the shadow of its leaf and not of its
// card. Bound only where the scene has a masked material (geometry.rs, GpuScene::has_masked);
// other materials' cutoff is 0 and passes every texel.
#ifndef ALPHA_MASK_GLSL
#define ALPHA_MASK_GLSL
#include "draw.glsl"

layout(set = 1, binding = 0) uniform sampler2D albedo_map;

void alpha_test(vec2 uv) {
    if (texture(albedo_map, uv).a < draw.surface.x) discard;
}

#endif
