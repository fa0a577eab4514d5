"""Regenerate the small textures of the sample library (deterministic).

Run: ``python samples/make_textures.py``.  Writes 64x64 PNGs to
``samples/textures/``: a diffuse checker, a specular map, a tangent-space
normal map, a height map for ``bump`` and an alpha mask.
"""

from __future__ import annotations

import os

import numpy as np
import OpenImageIO as oiio

N = 64
HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "textures")


def _write(name: str, pixels: np.ndarray) -> None:
    pixels = np.ascontiguousarray(np.clip(pixels, 0.0, 1.0) * 255.0 + 0.5, dtype=np.float64).astype(np.uint8)
    h, w = pixels.shape[:2]
    ch = 1 if pixels.ndim == 2 else pixels.shape[2]
    spec = oiio.ImageSpec(w, h, ch, oiio.UINT8)
    spec.attribute("png:compressionLevel", 9)
    out = oiio.ImageOutput.create(os.path.join(HERE, name))
    out.open(os.path.join(HERE, name), spec)
    out.write_image(pixels)
    out.close()


def main() -> None:
    os.makedirs(HERE, exist_ok=True)
    y, x = np.mgrid[0:N, 0:N].astype(np.float64)
    u, v = (x + 0.5) / N, (y + 0.5) / N
    # diffuse: a warm / cool checker, 8x8 squares
    check = ((x // 8 + y // 8) % 2)[..., None]
    diffuse = check * np.array([0.85, 0.55, 0.25]) + (1 - check) * np.array([0.2, 0.35, 0.6])
    _write("checker_diffuse.png", diffuse)
    # specular map: bright stripes
    spec = 0.15 + 0.85 * (np.sin(u * np.pi * 8) > 0)
    _write("stripes_specular.png", np.repeat(spec[..., None], 3, axis=2))
    # height map: round bumps
    height = 0.5 + 0.5 * np.cos(u * 2 * np.pi * 4) * np.cos(v * 2 * np.pi * 4)
    _write("bumps_height.png", height)
    # normal map from the same height (tangent space, +Z out of the surface)
    gy, gx = np.gradient(height * 4.0)
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    _write("bumps_normal.png", n * 0.5 + 0.5)
    # alpha: a disc, soft edge
    r = np.hypot(u - 0.5, v - 0.5)
    _write("disc_alpha.png", np.clip((0.45 - r) / 0.05, 0.0, 1.0))
    # emissive: a thin glowing ring
    ring = np.exp(-(((r - 0.3) / 0.04) ** 2))[..., None]
    _write("ring_emissive.png", ring * np.array([1.0, 0.6, 0.1]))


if __name__ == "__main__":
    main()
