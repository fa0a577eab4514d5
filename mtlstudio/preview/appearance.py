"""How different two pictures look: the mean CIE76 colour difference (CIELAB, D65 white) over the
pixels both cover, of the images as a viewer shows them (sRGB-encoded, clamped to [0, 1]).

Used by the appearance measure (does the exported USD look like the Blinn-Phong preview the artist
tuned? ``benchmarks/bench_appearance.py``, ``tests/test_appearance.py``) and by the fit of the
Ks / Ns -> specularColor / roughness mapping (``benchmarks/fit_specular.py``).  A difference of
about 2.3 is the smallest a viewer notices; under 3 is close, over 10 a different material.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.images import linear_to_srgb, srgb_to_linear

#: linear sRGB (D65) -> CIE XYZ (IEC 61966-2-1)
RGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                       [0.2126729, 0.7151522, 0.0721750],
                       [0.0193339, 0.1191920, 0.9503041]])
WHITE_D65 = RGB_TO_XYZ.sum(axis=1)


def lab(linear_rgb) -> np.ndarray:
    """CIELAB of linear sRGB colours (..., 3), as shown: clamped to [0, 1] and quantised to 8 bits
    the way a PNG thumbnail holds them."""
    shown = np.rint(linear_to_srgb(np.clip(linear_rgb, 0.0, 1.0)) * 255.0) / 255.0
    xyz = srgb_to_linear(shown) @ RGB_TO_XYZ.T / WHITE_D65
    d = 6.0 / 29.0
    f = np.where(xyz > d ** 3, np.cbrt(xyz), xyz / (3 * d * d) + 4.0 / 29.0)
    return np.stack([116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]), 200.0 * (f[..., 1] - f[..., 2])],
                    axis=-1)


def delta_e(a, b) -> np.ndarray:
    """CIE76 difference of two linear colour arrays (..., 3)."""
    return np.linalg.norm(lab(a) - lab(b), axis=-1)


def image_delta_e(a: np.ndarray, b: np.ndarray) -> float:
    """Mean CIE76 difference of two renders (premultiplied linear RGBA) over the pixels both cover
    (alpha above 0.99 in each); nan when they share none."""
    cov = (a[..., 3] > 0.99) & (b[..., 3] > 0.99)
    if not cov.any():
        return float("nan")
    return float(delta_e(a[cov, :3] / a[cov, 3:], b[cov, :3] / b[cov, 3:]).mean())


def sphere_samples(size: int, camera=(0.0, 0.0, 3.0), fov: float = 45.0):
    """``(P, N, V)`` at the centre of every pixel that sees the unit sphere from ``camera`` (looking
    at the origin): the shading points of a material thumbnail, analytically (for fits that shade
    thousands of materials without rasterising)."""
    from mtlstudio.preview.transforms import look_at, perspective

    inv = np.linalg.inv(perspective(fov) @ look_at(camera))
    c = (np.arange(size) + 0.5) / size * 2 - 1
    x, y = np.meshgrid(c, c[::-1])
    ends = [np.stack([x.ravel(), y.ravel(), np.full(x.size, z), np.ones(x.size)], 1) @ inv.T for z in (-1.0, 1.0)]
    o, f = (e[:, :3] / e[:, 3:] for e in ends)
    d = (f - o) / np.linalg.norm(f - o, axis=1, keepdims=True)
    b = np.sum(o * d, axis=1)
    disc = b * b - (np.sum(o * o, axis=1) - 1.0)
    hit = disc > 0
    t = -b[hit] - np.sqrt(disc[hit])
    P = o[hit] + d[hit] * t[:, None]
    return P, P / np.linalg.norm(P, axis=1, keepdims=True), -d[hit]


def percentile(values, q: float) -> float:
    """The q-th percentile (0..100) of a list, by linear interpolation (numpy's default)."""
    v = np.asarray([x for x in values if not math.isnan(x)], np.float64)
    return float(np.percentile(v, q)) if len(v) else float("nan")
