// Radiance and irradiance of the sky (constant or equirectangular map).
#ifndef SKY_GLSL
#define SKY_GLSL
#include "frame.glsl"

// Equirectangular coordinates of world direction d: u = 0.5 looks down -Z and grows
// towards +X; v = 0 is the zenith. Mirrors SkyMap::direction in src/scene/sky.rs.
vec2 equirect_uv(vec3 d) {
    float u = atan(d.x, -d.z) / TAU + 0.5;
    float v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2(u, v);
}

// Radiance arriving from world direction d, prefiltered to mip `lod`.
vec3 sky_radiance_lod(vec3 d, float lod) {
    if (SKY_IS_MAP) {
        return textureLod(sky_map, equirect_uv(d), lod).rgb * frame.sky_radiance;
    }
    return frame.sky_radiance;
}

// Radiance from d as one DO sample sees it: filtered over that sample's solid angle.
vec3 sky_radiance_sample(vec3 d) { return sky_radiance_lod(d, frame.sky_lod); }

// Radiance seen directly through a pixel.
vec3 sky_radiance_direct(vec3 d) { return sky_radiance_lod(d, 0.0); }

// Unoccluded irradiance E(n) of the sky from its SH9 coefficients (world normal n).
vec3 sky_irradiance(vec3 n) {
    vec3 e = frame.sky_sh[0].rgb * 0.282095
        + frame.sky_sh[1].rgb * (0.488603 * n.y)
        + frame.sky_sh[2].rgb * (0.488603 * n.z)
        + frame.sky_sh[3].rgb * (0.488603 * n.x)
        + frame.sky_sh[4].rgb * (1.092548 * n.x * n.y)
        + frame.sky_sh[5].rgb * (1.092548 * n.y * n.z)
        + frame.sky_sh[6].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0))
        + frame.sky_sh[7].rgb * (1.092548 * n.x * n.z)
        + frame.sky_sh[8].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
    // Band-limited SH can ring below zero opposite a bright sun; irradiance cannot.
    return max(e, vec3(0.0));
}

#endif
