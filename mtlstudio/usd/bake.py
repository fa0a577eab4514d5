"""Textures the USD exporter bakes next to its output, for statements UsdPreviewSurface reads another
way: ``map_Ns`` (an exponent multiplier) as a roughness texture, and a one-channel ``bump`` height
map as a tangent-space normal map."""

from __future__ import annotations

import os

import numpy as np

from mtlstudio.images import read_image, write_png8
from mtlstudio.mtl.semantics import LUMINANCE
from mtlstudio.usd.mapping import file_ident, roughness_from_ns, stem


def baked_name(out_name: str, material_name: str, what: str) -> str:
    """``<output stem>_<material>_<what>.png`` beside the output."""
    return os.path.join(os.path.dirname(os.path.abspath(out_name)),
                        f"{stem(out_name)}_{file_ident(material_name)}_{what}.png")


def bake_roughness(src: str, out: str, ns, ks, mode: str, channel: str | None) -> str:
    """``map_Ns`` read from ``src`` (the channel ``-imfchan`` names, else red) times ``Ns`` (1000
    when absent), through the roughness formula, written to ``out``."""
    img = read_image(src)
    px = img.pixels.astype(np.float64) / (1.0 if img.is_float or img.pixels.dtype != np.uint8 else 255.0)
    chan = {"r": 0, "g": 1, "b": 2, "m": 3}.get(channel, 0)
    ns_px = px[..., chan] * (ns if ns is not None else 1000.0)
    rough = roughness_from_ns(ns_px, mode, ks or (1.0, 1.0, 1.0))
    write_png8(out, np.clip(np.rint(rough[::-1] * 255.0), 0, 255).astype(np.uint8)[..., None])
    return out


def bump_kind(path: str) -> tuple[str, str | None]:
    """What a ``bump`` file is: ``("height", note)`` or ``("normal", note)``.  A bump map is a height
    map: one channel, or grey saved as RGB (R = G = B, the common case); only an image that really
    is a tangent-space normal map (blue-dominant, red and green around 0.5) is taken as one, and
    that is said.  Another colour image is read as height from its luminance, and that is said too."""
    img = read_image(path, 256)
    if img.channels <= 2:
        return "height", None
    rgb = img.pixels[..., :3].astype(np.float64) / (255.0 if img.pixels.dtype == np.uint8 else 1.0)
    if max(np.abs(rgb[..., 0] - rgb[..., 1]).max(), np.abs(rgb[..., 1] - rgb[..., 2]).max()) <= 2.5 / 255:
        return "height", None
    r, g, b = (float(rgb[..., k].mean()) for k in range(3))
    if b > 0.7 and b > r and b > g and abs(r - 0.5) < 0.15 and abs(g - 0.5) < 0.15:
        return "normal", ("used as a tangent-space normal map: it is blue-dominant with red and green around 0.5 "
                          "(a bump map is a height map; write norm for a normal map)")
    return "height", "a colour image: its luminance is used as the height"


def bake_normal(height_path: str, out: str, bm: float) -> str:
    """A height map (its first channel, or the luminance of a colour image) as a tangent-space
    normal map, written to ``out``."""
    img = read_image(height_path)
    px = img.pixels.astype(np.float64) / (255.0 if img.pixels.dtype == np.uint8 else 1.0)
    grey = img.channels <= 2 or np.array_equal(px[..., 0], px[..., 1]) and np.array_equal(px[..., 1], px[..., 2])
    h = px[..., 0] if grey else px[..., :3] @ np.array(LUMINANCE)
    h = h[::-1] * bm * 4.0  # back to file row order; 4: a unit height over the whole map is a gentle slope
    gy, gx = np.gradient(h)
    n = np.stack([-gx, gy, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    write_png8(out, np.clip(np.rint((n * 0.5 + 0.5) * 255.0), 0, 255).astype(np.uint8))
    return out
