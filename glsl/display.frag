#version 450
// Display pass: maps the frame, or any intermediate buffer (the report's test
// rendering), to the sRGB image that is shown or saved. The attachment is sRGB, so
// radiance is written linear; visualisations already in display space are linearised.
// The picture is the visible part of the frame: the shown buffer is read past the guard
// band.
#include "frame.glsl"
#include "color.glsl"

layout(set = 1, binding = 0) uniform sampler2D shown;

layout(push_constant) uniform DisplayPush {
    ivec4 mode;     // x: 0 radiance, 1 colour, 2 scalar channel, 3 signed vector, 4 depth, 5 mask; y: channel
    vec4 params;    // x: exposure; y, z: depth range shown (near, far)
} display;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy) + frame.guard_band;
    vec4 t = texelFetch(shown, px, 0);
    vec3 c;
    int mode = display.mode.x;
    if (mode == 0) {
        // Linear radiance times exposure; the sRGB attachment encodes it.
        out_color = vec4(clamp(safe_radiance(t.rgb) * display.params.x, 0.0, 1.0), 1.0);
        return;
    } else if (mode == 1) {
        // Already linear (an sRGB texture is decoded when fetched).
        out_color = vec4(clamp(t.rgb, 0.0, 1.0), 1.0);
        return;
    } else if (mode == 2) {
        c = vec3(clamp(t[display.mode.y], 0.0, 1.0));
    } else if (mode == 5) {
        c = vec3(t[display.mode.y] > 0.0 ? 1.0 : 0.0);
    } else if (mode == 3) {
        c = clamp(t.xyz * 0.5 + 0.5, 0.0, 1.0);
    } else {
        // Depth on a log scale between the nearest and farthest scene points.
        float lo = max(display.params.y, 1e-30);
        float hi = max(display.params.z, lo * 1.0001);
        float d = t.r;
        c = vec3(clamp(log(max(d, lo) / lo) / log(hi / lo), 0.0, 1.0));
    }
    out_color = vec4(srgb_to_linear(c), 1.0);
}
