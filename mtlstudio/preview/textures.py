"""Texture images for the preview, read through ``images.read_image`` and a ``FileResolver``.

A missing or unreadable texture gives a warning and a fallback: the map's neutral texel (white
for colour maps, so that Kd x map_Kd with the map missing is Kd, as the MTL means it and as the
exported USD's ``inputs:fallback`` shows it; a flat normal, no height, opaque, x1), or for a
UsdUVTexture its own ``inputs:fallback`` (``missing``).
"""

from __future__ import annotations

import functools

import numpy as np

from mtlstudio.images import TextureImage, read_image
from mtlstudio.mtl import statements as st
from mtlstudio.mtl.resolver import BESIDE, STATUS_TEXT

FALLBACK_SIZE = 8


def neutral_texel(key: str) -> tuple:
    """The texel a map reads where it has no texture: its statement's ``Preview.neutral`` (a flat
    normal for ``norm``, no height for ``bump``, white for the rest)."""
    row = st.BY_KEYWORD.get(key)
    return row.preview.neutral if row is not None and row.preview is not None else (1.0, 1.0, 1.0, 1.0)


@functools.lru_cache(maxsize=None)
def fallback(key: str, srgb: bool) -> TextureImage:
    """The stand-in for a texture that cannot be read (one shared image per kind, so the GPU
    copy is made once per batch)."""
    return constant(neutral_texel(key))


@functools.lru_cache(maxsize=64)
def constant(texel: tuple) -> TextureImage:
    """A small float image of one texel value (shared: made once per value)."""
    px = np.tile(np.array(texel, np.float32), (FALLBACK_SIZE, FALLBACK_SIZE, 1))
    px.setflags(write=False)  # shared by every use
    return TextureImage(px, True, 4, fallback=True)


def missing(slot) -> TextureImage:
    """What a texture that cannot be read is drawn as: a UsdUVTexture's ``fallback`` texel where it
    has one (``surface.TextureInput``), else the map's neutral texel (``fallback``)."""
    fb = getattr(slot, "fallback", None)
    if getattr(slot, "factor_black", False):  # (the factor as written: 0 0 0, as the export shows it)
        return constant((0.0, 0.0, 0.0, 1.0))
    return constant(tuple(float(x) for x in fb)) if fb is not None else fallback(slot.key, slot.srgb)


def remapped(image: TextureImage, how: str) -> TextureImage:
    """The texels as the preview uses them: ``roughness`` gives (1 - t)^2 per colour channel (the
    Ns multiplier of a roughness t under Blender's Ns = 1000 (1 - t)^2), as float32, alpha kept."""
    if how != "roughness":
        raise ValueError(f"unknown texture remap {how!r}")
    out = image.pixels.astype(np.float32)  # (a copy)
    if not image.is_float:
        out /= 255.0
    out[..., :3] = (1.0 - np.clip(out[..., :3], 0.0, 1.0)) ** 2
    out.setflags(write=False)
    return TextureImage(out, True, image.channels)


class TextureLoader:
    """Loads each texture once, through a resolver (``resolver.FileResolver``)."""

    def __init__(self, resolver, max_size: int | None = None):
        self.resolver = resolver
        self.max_size = max_size  # thumbnails need no 4K textures
        self._cache: dict[str, TextureImage | str] = {}
        self._pending: dict = {}  # path -> Future of a read started by prefetch

    @property
    def pending(self) -> int:
        """How many reads started by ``prefetch`` have not been taken by ``load`` yet."""
        return len(self._pending)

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
            return missing(slot), f"{slot.key} '{slot.path}': {hit}; using a fallback"
        note = None
        if self.resolver is not None and self.resolver.resolve(slot.path).status == BESIDE:
            note = f"{slot.key} '{slot.path}': not where the path says; the file of that name beside the MTL is used"
        remap = getattr(slot, "remap", None)
        if remap is not None:
            key = (slot.path, remap)
            if key not in self._cache:
                self._cache[key] = remapped(hit, remap)
            return self._cache[key], note
        return hit, note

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
