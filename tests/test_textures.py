"""Texture reading: reduced-size JPEG decoding against the full decode, prefetching, fallbacks."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import OpenImageIO as oiio
import pytest

from mtlstudio.preview.material import MapSlot
from mtlstudio.images import halve, read_image
from mtlstudio.preview.textures import TextureLoader, fallback
from mtlstudio.mtl.resolver import FileResolver


def _write(path, pixels, **attrs):
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.UINT8)
    for k, v in attrs.items():
        spec.attribute(k, v)
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec), oiio.geterror()
    out.write_image(pixels)
    out.close()


def _smooth_image(h, w, c):
    y, x = np.mgrid[0:h, 0:w] / max(h, w)
    chans = [0.5 + 0.4 * np.sin(6 * x + 2 * k) * np.cos(5 * y - k) for k in range(c)]
    return np.clip(np.rint(np.stack(chans, axis=-1) * 255), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("shape, max_size, expect", [
    ((1024, 2048, 3), 512, (256, 512)),  # decoded at 1/4
    ((600, 800, 3), 512, (300, 400)),  # 1/2
    ((1000, 1000, 1), 256, (250, 250)),  # grey, 1/4
    ((4096, 64, 3), 256, (256, 4)),  # past 1/8: halved after decoding
])
def test_large_jpeg_is_decoded_small_and_matches_the_full_decode(tmp_path, shape, max_size, expect):
    path = tmp_path / "big.jpg"
    _write(path, _smooth_image(*shape), **{"Compression": "jpeg:95"})
    small = read_image(str(path), max_size)
    assert small.pixels.shape == (*expect, 4) and small.pixels.dtype == np.uint8
    assert small.channels == shape[2] and not small.is_float
    full = read_image(str(path))  # OpenImageIO, full size, then halved like any other image
    px = full.pixels
    while px.shape[0] > expect[0] or px.shape[1] > expect[1]:
        px = halve(px)
    # the reduced inverse DCT is a low-pass filter like the box filter: the same picture
    diff = np.abs(small.pixels[: px.shape[0], : px.shape[1]].astype(int) - px.astype(int))
    assert diff.mean() < 2.0 and np.percentile(diff, 99) < 10


def test_small_jpeg_and_png_are_read_whole(tmp_path):
    img = _smooth_image(100, 60, 3)
    _write(tmp_path / "a.png", img)
    _write(tmp_path / "b.jpg", img)
    for name in ("a.png", "b.jpg"):
        t = read_image(str(tmp_path / name), 256)
        assert t.pixels.shape == (100, 60, 4)
    # rows bottom-up, opaque alpha added
    assert np.array_equal(read_image(str(tmp_path / "a.png"), 256).pixels[0, :, :3], img[-1])


def test_broken_jpeg_falls_back_to_openimageio_and_its_message(tmp_path):
    path = tmp_path / "broken.jpg"
    path.write_bytes(b"\xff\xd8\xff\xe0" + b"\0" * 40)
    with pytest.raises(Exception):
        read_image(str(path), 256)
    loader = TextureLoader(FileResolver(str(tmp_path)), max_size=256)
    image, warning = loader.load(MapSlot("map_Kd", "broken.jpg", True))
    assert image.fallback and warning.startswith("map_Kd 'broken.jpg': unreadable")


def test_prefetch_gives_what_load_gives(tmp_path):
    _write(tmp_path / "c.jpg", _smooth_image(700, 700, 3))
    slots = [MapSlot("map_Kd", "c.jpg", True), MapSlot("map_Ks", "missing.png", True)]
    direct = TextureLoader(FileResolver(str(tmp_path)), max_size=256)
    ahead = TextureLoader(FileResolver(str(tmp_path)), max_size=256)
    with ThreadPoolExecutor(2) as pool:
        ahead.prefetch(slots + slots, pool)  # twice: read once
        assert ahead.pending == 2
        for slot in slots:
            (a, wa), (b, wb) = direct.load(slot), ahead.load(slot)
            assert np.array_equal(a.pixels, b.pixels) and wa == wb
    assert ahead.pending == 0


def test_fallbacks_are_shared_and_read_only():
    a, b = fallback("map_Kd", True), fallback("map_Kd", True)
    assert a is b and not a.pixels.flags.writeable
    assert fallback("norm", False).pixels[0, 0].tolist() == [0.5, 0.5, 1.0, 1.0]


@pytest.mark.parametrize("shape, fmt", [((517, 1030, 4), "uint8"), ((300, 257, 3), "uint8"), ((130, 700, 1), "uint8"),
                                        ((260, 520, 4), "float"), ((200, 600, 3), "uint16"),
                                        ((333, 1000, 3), "tiled"), ((520, 260, 4), "tiled")])
def test_a_large_texture_is_reduced_as_it_is_read(tmp_path, shape, fmt, monkeypatch):
    """Read a band at a time and box-filtered by 2^k at once: the same picture as decoding it whole
    and halving k times (within one rounding), for 8-bit, 16-bit and float files, tiled EXRs (G3:
    a band is whole rows of tiles), odd sizes too."""
    import OpenImageIO as oiio

    from mtlstudio import images

    rng = np.random.default_rng(5)
    h, w, c = shape
    path = str(tmp_path / ("t.exr" if fmt == "float" else "t.png"))
    if fmt == "uint8":
        data, kind = rng.integers(0, 256, shape, dtype=np.uint8), oiio.UINT8
    elif fmt == "uint16":
        data, kind = rng.integers(0, 65536, shape, dtype=np.uint16), oiio.UINT16
    else:
        data, kind = (rng.random(shape) * 4).astype(np.float32), oiio.FLOAT
    path = str(tmp_path / "t.exr") if fmt == "tiled" else path
    spec = oiio.ImageSpec(w, h, c, kind)
    if fmt == "tiled":
        spec.tile_width, spec.tile_height = 64, 48  # (not a power of two: bands of whole tile rows all the same)
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(data)
    out.close()
    monkeypatch.setattr(images, "BAND_BYTES", 50_000)  # (many bands, a last one cut short)
    small = images.read_image(path, 64)
    full = images.read_image(path, None).pixels[::-1]
    ref = full.copy()
    for _ in range(images.halvings(w, h, 64)):
        ref = images.halve(ref)
    got = small.pixels[::-1]
    assert got.shape == ref.shape and max(got.shape[:2]) <= 64
    tol = 1 if fmt == "uint8" else 2e-6 * 4
    if fmt == "tiled":
        inp = oiio.ImageInput.open(path)
        assert inp.spec().tile_width == 64  # (the file really is tiled)
        inp.close()
    assert np.abs(got.astype(np.float64) - ref.astype(np.float64)).max() <= tol


def test_a_strip_texture_is_reduced_along_its_long_side(tmp_path):
    """Hardening G2: a 1 x 40000 texture (halving stops at one pixel) is reduced to the preview's size
    along its long side, and draws (not black, no GPU size error)."""
    import numpy as np

    from mtlstudio.images import read_image, write_image

    px = np.zeros((1, 40000, 4), np.float32)
    px[..., 0] = 1.0
    px[..., 3] = 1.0
    write_image(str(tmp_path / "strip.png"), px)
    img = read_image(str(tmp_path / "strip.png"), max_size=4096)
    assert img.pixels.shape[:2] == (1, 2500) and img.pixels[0, 0, 0] == 255
    from mtlstudio.cli import main

    (tmp_path / "s.mtl").write_text("newmtl s\nKd 1 1 1\nmap_Kd strip.png\nillum 0\n")
    out = tmp_path / "s.exr"
    assert main(["render", str(tmp_path / "s.mtl"), "--size", "32", "-o", str(out)]) == 0
    shown = read_image(str(out)).pixels
    assert shown[16, 16, 0] > 0.9 and shown[16, 16, 1] < 0.05  # the strip's red, not black
