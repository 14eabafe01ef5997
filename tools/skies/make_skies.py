#!/usr/bin/env python3
"""Writes the equirectangular sky maps of the evaluated sky-map scenes (tests/scenes/skies/).

Each map is made here from a few analytic regions, so that nothing is downloaded and
every texel's value is known: a blue dome with a dark ground and a low, warm sun about
25 degrees wide (sun.hdr); a dark surround with one bright window patch low over the
horizon (window.hdr); a strongly coloured environment, red, green and blue by direction
(coloured.hdr); and, to test that the renderer and the path tracer turn a map alike, a
dim grey with a red, a green and a blue lobe towards +X, +Y and +Z (axes.hdr). Radiance
RGBE files, flat scanlines, 256 x 128 texels, in ssdo's
convention (glsl/common/sky.glsl): u = 0.5 looks down -Z and grows towards +X, v = 0 is
the zenith. Standard library only.

    python3 tools/skies/make_skies.py [OUT_DIR]      (default: tests/scenes/skies)
"""

import math
import os
import sys

WIDTH, HEIGHT = 256, 128


def direction(u, v):
    """World direction of texel coordinates (u, v) in [0, 1]^2."""
    phi = (u - 0.5) * 2.0 * math.pi
    theta = v * math.pi
    return (math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi))


def unit(x, y, z):
    n = math.sqrt(x * x + y * y + z * z)
    return (x / n, y / n, z / n)


def angle_between(a, b):
    return math.acos(max(-1.0, min(1.0, a[0] * b[0] + a[1] * b[1] + a[2] * b[2])))


def smoothstep(e0, e1, x):
    t = max(0.0, min(1.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


def mix(a, b, t):
    return tuple(x + (y - x) * t for x, y in zip(a, b))


def scale(c, s):
    return tuple(x * s for x in c)


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def dome(d):
    """A blue sky above, a dark ground below, a soft horizon between."""
    zenith, horizon, ground = (0.20, 0.36, 0.85), (0.62, 0.72, 0.95), (0.045, 0.04, 0.035)
    up = d[1]
    sky = mix(horizon, zenith, math.sqrt(max(up, 0.0)))
    return mix(ground, sky, smoothstep(-0.04, 0.04, up))


# The sun: 12 degrees above the horizon, towards +X and a little -Z, 25 degrees wide.
SUN = unit(math.cos(math.radians(12)) * math.sin(math.radians(60)), math.sin(math.radians(12)),
           -math.cos(math.radians(12)) * math.cos(math.radians(60)))


def sun_sky(d):
    r = math.degrees(angle_between(d, SUN))
    return add(dome(d), scale((1.0, 0.78, 0.52), 18.0 * (1.0 - smoothstep(11.0, 13.5, r))))


def window(d):
    """A dark surround (0.02) and one bright opening towards +Z: 5 to 35 degrees above
    the horizon, 40 degrees wide."""
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, d[1]))))
    azimuth = math.degrees(math.atan2(d[0], d[2]))  # 0 towards +Z
    inside = smoothstep(3.5, 5.0, elevation) * (1.0 - smoothstep(35.0, 36.5, elevation))
    inside *= 1.0 - smoothstep(19.0, 21.0, abs(azimuth))
    return add((0.02, 0.02, 0.022), scale((6.0, 6.1, 6.4), inside))


def coloured(d):
    """Red towards +X, green towards -X, blue overhead, a dark magenta ground."""
    side = 0.5 + 0.5 * d[0]
    walls = mix((0.08, 0.9, 0.15), (1.3, 0.12, 0.08), smoothstep(0.3, 0.7, side))
    top = (0.12, 0.2, 1.4)
    sky = mix(walls, top, smoothstep(0.35, 0.85, d[1]))
    return mix((0.18, 0.04, 0.14), sky, smoothstep(-0.05, 0.05, d[1]))


def axes(d):
    """A dim grey (0.05) with three coloured lobes about 50 degrees wide: red towards +X,
    green towards +Y, blue towards +Z. Any turn or mirror of the map shows."""
    def lobe(axis):
        return 1.0 - smoothstep(20.0, 30.0, math.degrees(angle_between(d, axis)))
    c = (0.05, 0.05, 0.05)
    c = add(c, scale((3.0, 0.2, 0.1), lobe((1.0, 0.0, 0.0))))
    c = add(c, scale((0.1, 2.5, 0.2), lobe((0.0, 1.0, 0.0))))
    return add(c, scale((0.1, 0.3, 3.0), lobe((0.0, 0.0, 1.0))))


def rgbe(c):
    """One texel as Radiance RGBE bytes (Ward's shared exponent)."""
    m = max(c)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    mantissa, exponent = math.frexp(m)
    f = mantissa * 256.0 / m
    return bytes((min(255, int(c[0] * f)), min(255, int(c[1] * f)), min(255, int(c[2] * f)), exponent + 128))


def write_hdr(path, radiance):
    rows = []
    for y in range(HEIGHT):
        row = bytearray()
        for x in range(WIDTH):
            row += rgbe(radiance(direction((x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)))
        # A flat scanline that began with 2, 2 and a byte below 128 would read as a
        # run-length encoded one: nudge its first texel's green mantissa.
        if row[0] == 2 and row[1] == 2 and row[2] < 128:
            row[1] = 3
        rows.append(bytes(row))
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {HEIGHT} +X {WIDTH}\n".encode()
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header)
        for row in rows:
            f.write(row)
    os.replace(tmp, path)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..", "tests", "scenes", "skies")
    os.makedirs(out, exist_ok=True)
    for name, fn in (("sun.hdr", sun_sky), ("window.hdr", window), ("coloured.hdr", coloured), ("axes.hdr", axes)):
        write_hdr(os.path.join(out, name), fn)
        print(f"wrote {os.path.join(out, name)}", file=sys.stderr)


if __name__ == "__main__":
    main()
