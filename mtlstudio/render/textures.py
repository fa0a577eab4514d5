"""Texture images for the preview, read through OpenImageIO.

Images come back as float32 RGBA arrays with row 0 at the *bottom* (OBJ's
v = 0), together with whether the file held floating-point data (EXR, HDR:
linear, HDR values kept) or 8/16-bit data (colour maps are then sRGB).
A missing or unreadable texture gives a warning and a fallback: a
magenta / black checker for colour maps (visible on purpose), a neutral
value for scalar maps (flat normal, zero height, opaque, x1).
"""

from __future__ import annotations

import functools
import io
from dataclasses import dataclass

import numpy as np

from mtlstudio.mtl.resolver import STATUS_TEXT

FALLBACK_SIZE = 8


@dataclass(frozen=True)
class TextureImage:
    pixels: np.ndarray  # (h, w, 4): uint8 as stored (sRGB-encoded for colour maps), or float32 (linear)
    is_float: bool  # float data: linear, never sRGB-decoded
    channels: int  # channels in the file (1..4)
    fallback: bool = False


def _expand(px: np.ndarray) -> np.ndarray:
    """Any channel count to RGBA (grey to RGB, opaque when there is no alpha), rows flipped."""
    h, w, c = px.shape
    one = 255 if px.dtype == np.uint8 else 1.0
    out = np.empty((h, w, 4), px.dtype)
    src = px[::-1]
    if c <= 2:
        out[..., :3] = src[..., :1]
    else:
        out[..., :3] = src[..., :3]
    if c in (2, 4):
        out[..., 3] = src[..., c - 1]
    else:
        out[..., 3] = one
    return out


def _halve(px: np.ndarray) -> np.ndarray:
    """A 2 x 2 box reduction (odd edges dropped)."""
    h, w = px.shape[0] // 2 * 2, px.shape[1] // 2 * 2
    wide = np.uint16 if px.dtype == np.uint8 else np.float32
    a = px[0:h:2, 0:w:2].astype(wide)
    a += px[1:h:2, 0:w:2]
    a += px[0:h:2, 1:w:2]
    a += px[1:h:2, 1:w:2]
    if px.dtype == np.uint8:
        return ((a + 2) // 4).astype(np.uint8)
    return a * np.float32(0.25)


def _read_jpeg(data: bytes, max_size: int) -> TextureImage | None:
    """A plain grey / RGB JPEG (the file's bytes) through Pillow: decoded straight at 1/2, 1/4 or 1/8 scale when it is
    large (libjpeg's reduced inverse DCT, ``draft``; the largest scale that still halves down to
    ``max_size``), in one decoder call, and made RGBA and bottom-up by Pillow.  Few steps that
    need the GIL: on a reading thread beside the OBJ parse each one can wait for it.  None when the
    file is no such JPEG (CMYK, broken...): OpenImageIO reads it then."""
    try:
        from PIL import Image
    except ImportError:
        return None
    try:
        with Image.open(io.BytesIO(data), formats=("JPEG",)) as im:
            if im.mode not in ("RGB", "L"):
                return None
            channels = len(im.mode)
            w, h = im.size
            k = 0
            while k < 3 and max(w, h) > max_size * (1 << k):
                k += 1
            if k:
                im.draft(im.mode, (-(-w // (1 << k)), -(-h // (1 << k))))
            im.decodermaxblock = max(len(data), 65536)  # the whole file in one decode call
            im.load()
            px = np.asarray(im.convert("RGBA").transpose(Image.Transpose.FLIP_TOP_BOTTOM))
    except Exception:  # not a JPEG Pillow reads: leave it to OpenImageIO and its message
        return None
    while max(px.shape[:2]) > max_size and min(px.shape[:2]) >= 2:
        px = _halve(px)
    return TextureImage(px, False, channels)


def read_image(path: str, max_size: int | None = None) -> TextureImage:
    """Read an image file (8-bit data stays 8-bit); with ``max_size``, halve it until it fits
    (large JPEGs are decoded at reduced size instead).  Raises ``OSError`` with OpenImageIO's
    message when it cannot."""
    import OpenImageIO as oiio

    if max_size:
        with open(path, "rb") as f:
            head = f.read(3)
            data = head + f.read() if head == b"\xff\xd8\xff" else None  # a JPEG: read once, here
        small = _read_jpeg(data, max_size) if data is not None else None
        if small is not None:
            return small
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise OSError(oiio.geterror() or f"cannot open {path}")
    try:
        spec = inp.spec()
        is_float = spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)
        eight_bit = spec.format.basetype in (oiio.UINT8, oiio.INT8)
        px = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8 if eight_bit else oiio.FLOAT)
        if px is None:
            raise OSError(inp.geterror() or f"cannot read {path}")
    finally:
        inp.close()
    px = np.asarray(px).reshape(spec.height, spec.width, spec.nchannels)
    if not eight_bit:
        px = np.nan_to_num(px.astype(np.float32), nan=0.0, posinf=65504.0, neginf=0.0)
        if not is_float:  # 16-bit integer data: keep it as floats in [0, 1], sRGB-encoded like 8-bit
            px = np.clip(px, 0.0, 1.0)
    while max_size and max(px.shape[:2]) > max_size and min(px.shape[:2]) >= 2:
        px = _halve(px)
    return TextureImage(_expand(px), bool(is_float), int(spec.nchannels))


@functools.lru_cache(maxsize=None)
def fallback(key: str, srgb: bool) -> TextureImage:
    """The stand-in for a texture that cannot be read (one shared image per kind, so the GPU
    copy is made once per batch)."""
    n = FALLBACK_SIZE
    if srgb:
        y, x = np.mgrid[0:n, 0:n]
        on = ((x // 2 + y // 2) % 2 == 0)[..., None]
        px = np.where(on, np.array([1.0, 0.0, 1.0, 1.0], np.float32), np.array([0.0, 0.0, 0.0, 1.0], np.float32))
    else:
        value = {"norm": (0.5, 0.5, 1.0, 1.0), "bump": (0.0, 0.0, 0.0, 1.0)}.get(key, (1.0, 1.0, 1.0, 1.0))
        px = np.tile(np.array(value, np.float32), (n, n, 1))
    px = px.astype(np.float32)
    px.setflags(write=False)  # shared by every use
    return TextureImage(px, True, 4, fallback=True)


class TextureLoader:
    """Loads each texture once, through a resolver (``resolver.FileResolver``)."""

    def __init__(self, resolver, max_size: int | None = None):
        self.resolver = resolver
        self.max_size = max_size  # thumbnails need no 4K textures
        self._cache: dict[str, TextureImage | str] = {}
        self._pending: dict = {}  # path -> Future of a read started by prefetch

    def prefetch(self, slots, executor) -> None:
        """Start reading these textures on ``executor``'s threads (the decoders release the GIL),
        so that they are ready when ``load`` asks: a model's geometry is parsed meanwhile."""
        todo = [s.path for s in slots if s.path not in self._cache and s.path not in self._pending]
        # the largest files first: with two reading threads the longest decode overlaps the others
        for path in sorted(dict.fromkeys(todo), key=self._file_size, reverse=True):
            self._pending[path] = executor.submit(self._load, path)

    def _file_size(self, name: str) -> int:
        import os

        r = self.resolver.resolve(name) if self.resolver is not None else None
        try:
            return os.stat(r.path).st_size if r is not None and r.found else 0
        except OSError:
            return 0

    def load(self, slot) -> tuple[TextureImage, str | None]:
        """``(image, warning or None)``; never raises."""
        hit = self._cache.get(slot.path)
        if hit is None:
            fut = self._pending.pop(slot.path, None)
            hit = self._cache[slot.path] = fut.result() if fut is not None else self._load(slot.path)
        if isinstance(hit, str):
            return fallback(slot.key, slot.srgb), f"{slot.key} '{slot.path}': {hit}; using a fallback"
        return hit, None

    def _load(self, name: str):
        if self.resolver is None:
            return "no folder to look textures up in"
        r = self.resolver.resolve(name)
        if not r.found:
            return STATUS_TEXT.get(r.status, r.status)
        try:
            return read_image(r.path, self.max_size)
        except Exception as e:  # OIIO raises various things for broken files
            return f"unreadable ({str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__})"
