"""Texture images for the preview, read through OpenImageIO.

Images come back as float32 RGBA arrays with row 0 at the *bottom* (OBJ's
v = 0), together with whether the file held floating-point data (EXR, HDR:
linear, HDR values kept) or 8/16-bit data (colour maps are then sRGB).
A missing or unreadable texture gives a warning and a fallback: a
magenta / black checker for colour maps (visible on purpose), a neutral
value for scalar maps (flat normal, zero height, opaque, x1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FALLBACK_SIZE = 8


@dataclass(frozen=True)
class TextureImage:
    pixels: np.ndarray  # (h, w, 4) float32, values as stored (sRGB-encoded for 8-bit colour maps)
    is_float: bool  # float data: linear, never sRGB-decoded
    channels: int  # channels in the file (1..4)
    fallback: bool = False


def _expand(px: np.ndarray) -> np.ndarray:
    h, w, c = px.shape
    if c == 1:
        return np.concatenate([np.repeat(px, 3, axis=2), np.ones((h, w, 1), px.dtype)], axis=2)
    if c == 2:
        return np.concatenate([np.repeat(px[..., :1], 3, axis=2), px[..., 1:2]], axis=2)
    if c == 3:
        return np.concatenate([px, np.ones((h, w, 1), px.dtype)], axis=2)
    return px[..., :4]


def read_image(path: str) -> TextureImage:
    """Read an image file; raises ``OSError`` with OpenImageIO's message when it cannot."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise OSError(oiio.geterror() or f"cannot open {path}")
    try:
        spec = inp.spec()
        is_float = spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)
        px = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        if px is None:
            raise OSError(inp.geterror() or f"cannot read {path}")
    finally:
        inp.close()
    px = np.asarray(px, np.float32).reshape(spec.height, spec.width, spec.nchannels)
    px = np.nan_to_num(px, nan=0.0, posinf=65504.0, neginf=0.0)
    return TextureImage(np.ascontiguousarray(_expand(px)[::-1]), bool(is_float), int(spec.nchannels))


def fallback(key: str, srgb: bool) -> TextureImage:
    n = FALLBACK_SIZE
    if srgb:
        y, x = np.mgrid[0:n, 0:n]
        on = ((x // 2 + y // 2) % 2 == 0)[..., None]
        px = np.where(on, np.array([1.0, 0.0, 1.0, 1.0], np.float32), np.array([0.0, 0.0, 0.0, 1.0], np.float32))
    else:
        value = {"norm": (0.5, 0.5, 1.0, 1.0), "bump": (0.0, 0.0, 0.0, 1.0)}.get(key, (1.0, 1.0, 1.0, 1.0))
        px = np.tile(np.array(value, np.float32), (n, n, 1))
    return TextureImage(px.astype(np.float32), True, 4, fallback=True)


class TextureLoader:
    """Loads each texture once, through a resolver (``resolver.FileResolver``)."""

    def __init__(self, resolver):
        self.resolver = resolver
        self._cache: dict[str, TextureImage | str] = {}

    def load(self, slot) -> tuple[TextureImage, str | None]:
        """``(image, warning or None)``; never raises."""
        hit = self._cache.get(slot.path)
        if hit is None:
            hit = self._cache[slot.path] = self._load(slot.path)
        if isinstance(hit, str):
            return fallback(slot.key, slot.srgb), f"{slot.key} '{slot.path}': {hit}; using a fallback"
        return hit, None

    def _load(self, name: str):
        if self.resolver is None:
            return "no folder to look textures up in"
        r = self.resolver.resolve(name)
        if not r.found:
            return {"missing": "file not found", "outside": "path leaves the MTL's folder (not read)",
                    "not-file": "not a regular file"}.get(r.status, r.status)
        try:
            return read_image(r.path)
        except Exception as e:  # OIIO raises various things for broken files
            return f"unreadable ({str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__})"
