"""Textures the USD exporter bakes next to its output, for statements UsdPreviewSurface reads another
way: ``map_Ns`` (an exponent multiplier) as a roughness texture, and a one-channel ``bump`` height
map as a tangent-space normal map."""

from __future__ import annotations

import os

import numpy as np

from mtlstudio.images import read_image, write_png8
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


def bake_normal(height_path: str, out: str, bm: float) -> str:
    """A one-channel height map as a tangent-space normal map, written to ``out``."""
    img = read_image(height_path)
    h = img.pixels[..., 0].astype(np.float64) / (255.0 if img.pixels.dtype == np.uint8 else 1.0)
    h = h[::-1] * bm * 4.0  # back to file row order; 4: a unit height over the whole map is a gentle slope
    gy, gx = np.gradient(h)
    n = np.stack([-gx, gy, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    write_png8(out, np.clip(np.rint((n * 0.5 + 0.5) * 255.0), 0, 255).astype(np.uint8))
    return out
