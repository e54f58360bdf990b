#!/usr/bin/env python3
"""Writes scenes/sky.hdr: a small equirectangular sky (Radiance RGBE, flat scanlines) for native scene
files' `environment.map` (docs/scene-format.md).

Usage: tools/make_sky_hdr.py [OUTPUT]   (default: scenes/sky.hdr beside this folder)

64 x 32 texels, row 0 at the zenith (+Y), the usual equirectangular layout. Linear radiance: a blue sky
that brightens towards the horizon, a grey ground below it, and a small warm sun 30 degrees up.
"""

import math
import os
import sys

W, H = 64, 32


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    e = math.frexp(m)[1]
    s = 256.0 / (2.0 ** e)
    return bytes((int(r * s), int(g * s), int(b * s), e + 128))


def radiance(theta, phi):
    y = math.cos(theta)  # +Y up
    if y < 0.0:
        return (0.25, 0.23, 0.2)
    t = 1.0 - y
    sky = (0.25 + 0.55 * t, 0.45 + 0.4 * t, 0.9 + 0.05 * t)
    sun_dir = (math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0)
    d = (math.sin(theta) * math.cos(phi), y, math.sin(theta) * math.sin(phi))
    cos_sun = sum(a * b for a, b in zip(d, sun_dir))
    if cos_sun > math.cos(math.radians(6)):
        return (40.0, 34.0, 26.0)
    return sky


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "scenes", "sky.hdr")
    data = bytearray(b"#?RADIANCE\n# raystack tools/make_sky_hdr.py\nFORMAT=32-bit_rle_rgbe\n\n")
    data += ("-Y %d +X %d\n" % (H, W)).encode()
    for j in range(H):
        theta = math.pi * (j + 0.5) / H
        for i in range(W):
            phi = 2.0 * math.pi * (i + 0.5) / W
            data += rgbe(*radiance(theta, phi))
    with open(out, "wb") as f:
        f.write(data)


if __name__ == "__main__":
    main()
