"""Images in and out, shared by the renderer, the USD exporter and the batch.

Reading (``read_image``): float32 or uint8 RGBA arrays with row 0 at the *bottom* (OBJ's v = 0),
together with whether the file held floating-point data (EXR, HDR: linear, HDR values kept) or
8/16-bit data (colour maps are then sRGB); large images can be read reduced.

Writing (``write_image``): renders are linear, premultiplied RGBA float.  EXR keeps exactly that (linear
float RGBA, alpha = coverage, HDR values kept).  PNG, TIFF and JPEG are
display images: colour is un-premultiplied, clamped to [0, 1] and
sRGB-encoded; JPEG has no alpha, so it gets the image over black.
Every file is written to a temporary name and renamed into place.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass

import numpy as np

from mtlstudio.fileio import atomic_output
from mtlstudio.mtl.resolver import limit_from_env

FORMATS = {".png": "png", ".exr": "exr", ".jpg": "jpg", ".jpeg": "jpg", ".tif": "tif", ".tiff": "tif"}


def srgb_to_linear(c):
    """The sRGB transfer function's inverse (IEC 61966-2-1), float64, for values in [0, 1]."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """The sRGB transfer function (IEC 61966-2-1) of values clamped to [0, 1], float64."""
    c = np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


_LUT_BITS = 16
#: linear value quantised to 16 bits -> 8-bit sRGB code (exact to the 8-bit rounding)
_SRGB_LUT = np.clip(np.rint(linear_to_srgb((np.arange(2 ** _LUT_BITS) + 0.5) / 2 ** _LUT_BITS) * 255), 0,
                    255).astype(np.uint8)


def _encode(linear: np.ndarray) -> np.ndarray:
    idx = np.clip(linear * float(2 ** _LUT_BITS), 0, 2 ** _LUT_BITS - 1).astype(np.uint16)
    return _SRGB_LUT[idx]


def display_pixels(rgba: np.ndarray, *, alpha: bool = True) -> np.ndarray:
    """uint8 sRGB pixels of a premultiplied linear image (straight alpha when ``alpha``)."""
    rgba = np.asarray(rgba, np.float32)
    a = np.clip(rgba[..., 3:4], 0.0, 1.0)
    if alpha:
        with np.errstate(divide="ignore", invalid="ignore"):
            rgb = np.where(a > 0, rgba[..., :3] / np.where(a > 0, a, 1.0), 0.0)
        a8 = np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)
        return np.concatenate([_encode(rgb), a8], axis=-1)
    return _encode(rgba[..., :3])


def image_format(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"{path}: unknown image format '{ext}' (use .png, .exr, .jpg or .tif)")
    return FORMATS[ext]


def output_spec(path: str, width: int, height: int, channels: int, pixel_type):
    """The OpenImageIO spec every image mtlstudio writes uses: EXR zip-compressed; PNG quick to
    write, straight alpha; JPEG quality 95 (3 channels: JPEG has no alpha); no time stamp."""
    import OpenImageIO as oiio

    fmt = image_format(path)
    if fmt == "jpg":
        channels = min(channels, 3)
    spec = oiio.ImageSpec(width, height, channels, pixel_type)
    if fmt == "exr":
        spec.attribute("compression", "zip")
    elif fmt != "jpg":
        spec.attribute("oiio:UnassociatedAlpha", 1)  # the alpha is straight already
    if fmt == "png":
        # zlib level 3 and no row filter: much faster to write than the defaults (level 6, adaptive
        # filters), files somewhat larger (docs/benchmarks.md, design measurements)
        spec.attribute("png:compressionLevel", 3)
        spec.attribute("png:filter", 8)
    if fmt == "jpg":
        spec.attribute("Compression", "jpeg:95")
    spec.attribute("Software", "mtlstudio")
    spec.attribute("DateTime", "")  # same input, same bytes
    return spec


def write_image(path: str, rgba: np.ndarray) -> None:
    """Write an image; the format follows the extension.  ``rgba`` is a premultiplied linear float
    image, or (for PNG, TIFF, JPEG) display pixels already encoded (uint8, as ``display_pixels``)."""
    import OpenImageIO as oiio

    fmt = image_format(path)
    h, w = rgba.shape[:2]
    if fmt == "exr":
        if rgba.dtype == np.uint8:
            raise ValueError(f"{path}: EXR needs the linear float image, not display pixels")
        pixels = np.ascontiguousarray(rgba, np.float32)
        spec = output_spec(path, w, h, 4, oiio.FLOAT)
    else:
        pixels = rgba if rgba.dtype == np.uint8 else display_pixels(rgba, alpha=fmt != "jpg")
        spec = output_spec(path, w, h, pixels.shape[2], oiio.UINT8)
    _write_pixels(path, None, spec, pixels)


def _write_pixels(path: str, suffix: str | None, spec, pixels: np.ndarray) -> None:
    """Write ``pixels`` by ``spec`` to ``path`` through OpenImageIO, atomically (the temporary
    named with ``suffix``, default the path's extension); its error message taken (never left
    pending), as an ``OSError``."""
    import OpenImageIO as oiio

    with atomic_output(path, suffix=suffix) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            why = oiio.geterror() if out is None else out.geterror() or oiio.geterror()
            raise OSError(f"{path}: cannot write: {why}")
        ok = out.write_image(pixels)
        error = "" if ok else (out.geterror() or oiio.geterror())
        out.close()
        if not ok:
            raise OSError(f"{path}: cannot write: {error}")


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


def halve(px: np.ndarray) -> np.ndarray:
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
        Image = pillow()
    except ImportError:
        return None
    try:
        with Image.open(io.BytesIO(data), formats=("JPEG",)) as im:
            if im.mode not in ("RGB", "L"):
                return None
            channels = len(im.mode)
            w, h = im.size
            _check_pixels(w, h)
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
        px = halve(px)
    return TextureImage(px, False, channels)


#: the largest texture read, in pixels (16k x 16k): a 420 KB PNG can declare 12000 x 12000 pixels
#: and take gigabytes; ``MTLSTUDIO_MAX_TEXTURE_PIXELS`` in the environment changes it
MAX_TEXTURE_PIXELS, PIXELS_PROBLEM = limit_from_env("MTLSTUDIO_MAX_TEXTURE_PIXELS", 16384 * 16384, 1, 2.0 ** 40)


def pillow():
    """Pillow's ``Image``, its own decompression-bomb limit off: mtlstudio's (``_check_pixels``,
    ``MTLSTUDIO_MAX_TEXTURE_PIXELS``) is checked before any pixel is decoded, and says so in its
    own words (a 12000 x 12000 PNG within it gave Pillow's "could be decompression bomb DOS attack")."""
    from PIL import Image

    Image.MAX_IMAGE_PIXELS = None
    return Image


def _check_pixels(width: int, height: int) -> None:
    if PIXELS_PROBLEM is not None:
        raise OSError(22, PIXELS_PROBLEM)
    if width * height > MAX_TEXTURE_PIXELS:
        raise OSError(27, f"{width} x {height} pixels is over the texture limit of {MAX_TEXTURE_PIXELS} pixels "
                          "(MTLSTUDIO_MAX_TEXTURE_PIXELS raises it)")


def _verify_png(path: str) -> None:
    """A broken PNG is refused here, with one clear message: libpng would print its own
    ``libpng error:`` line straight to the terminal before OpenImageIO gives up."""
    with open(path, "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            return
    Image = pillow()
    try:
        with Image.open(path) as im:
            im.verify()  # every chunk's length and checksum, without decoding the pixels
    except Exception as e:  # Pillow raises SyntaxError, OSError, struct.error... for broken files
        raise OSError(f"a broken PNG file ({str(e).strip() or type(e).__name__})") from None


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
    _verify_png(path)
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise OSError(oiio.geterror() or f"cannot open {path}")
    try:
        spec = inp.spec()
        _check_pixels(spec.width, spec.height)  # before any pixel is decoded
        is_float = spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)
        eight_bit = spec.format.basetype in (oiio.UINT8, oiio.INT8)
        k = halvings(spec.width, spec.height, max_size)
        if k and spec.depth <= 1:  # reduced as it is read (scanline or tiled): never the whole image in memory
            px = _read_reduced(inp, spec, k, eight_bit, path)
        else:
            px = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8 if eight_bit else oiio.FLOAT)
            if px is None:
                raise OSError(inp.geterror() or f"cannot read {path}")
            px = _clean(np.asarray(px).reshape(spec.height, spec.width, spec.nchannels), eight_bit, is_float)
            for _ in range(k):
                px = halve(px)
    finally:
        inp.close()
    if not eight_bit and not is_float:  # 16-bit integer data: floats in [0, 1], sRGB-encoded like 8-bit
        px = np.clip(px, 0.0, 1.0)
    while max_size and max(px.shape[:2]) > max_size:  # a strip (1 x 40000): its long side alone
        px = halve_axis(px, 0 if px.shape[0] > px.shape[1] else 1)
    return TextureImage(_expand(px), bool(is_float), int(spec.nchannels))


def halve_axis(px: np.ndarray, axis: int) -> np.ndarray:
    """Pairs of pixels along one axis averaged (an odd last one dropped)."""
    n = px.shape[axis] // 2 * 2
    a = np.take(px, np.arange(0, n, 2), axis=axis).astype(np.uint16 if px.dtype == np.uint8 else np.float32)
    a += np.take(px, np.arange(1, n, 2), axis=axis)
    if px.dtype == np.uint8:
        return ((a + 1) // 2).astype(np.uint8)
    return a * np.float32(0.5)


def halvings(width: int, height: int, max_size: int | None) -> int:
    """How many 2 x 2 reductions bring an image within ``max_size`` (none below 1 pixel a side)."""
    k = 0
    while max_size and max(width, height) > max_size and min(width, height) >= 2:
        width, height, k = width // 2, height // 2, k + 1
    return k


def _clean(px: np.ndarray, eight_bit: bool, is_float: bool) -> np.ndarray:
    if eight_bit:
        return px
    return np.nan_to_num(px.astype(np.float32), nan=0.0, posinf=65504.0, neginf=0.0)


#: rows of source pixels decoded at a time by ``_read_reduced`` (about this many bytes a band)
BAND_BYTES = 4 * 2 ** 20


def _read_reduced(inp, spec, k: int, eight_bit: bool, path: str) -> np.ndarray:
    """An image read a band of rows at a time (scanlines, or whole rows of tiles: a tiled EXR of
    16384 x 16384 is not decoded whole) and each band box-filtered by 2^k at once (what ``k``
    halvings give, one rounding instead of k): memory is one band and the result, whatever the
    image's size (an 8192 x 8192 PNG for a 128-pixel thumbnail)."""
    import math

    import OpenImageIO as oiio

    f = 1 << k
    c, w_out, h_out = spec.nchannels, spec.width >> k, spec.height >> k
    per_row = spec.width * c * (1 if eight_bit else 4)
    th = spec.tile_height if spec.tile_width else 0
    step = f * th // math.gcd(f, th) if th else f  # (whole blocks of f rows, and whole rows of tiles)
    rows = max(1, BAND_BYTES // max(1, per_row * step)) * step
    out = np.empty((h_out, w_out, c), np.uint8 if eight_bit else np.float32)
    wide = np.uint32 if eight_bit else np.float64
    kind = oiio.UINT8 if eight_bit else oiio.FLOAT
    for y0 in range(0, h_out * f, rows):
        y1 = min(y0 + rows, h_out * f)
        if th:  # (tiles are read in whole rows: up to the band's end or the image's)
            end = min(y0 + rows, spec.height)
            band = inp.read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y0, spec.y + end, spec.z, spec.z + 1,
                                  0, c, kind)
        else:
            end = y1
            band = inp.read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, c, kind)
        if band is None:
            raise OSError(inp.geterror() or f"cannot read {path}")
        band = _clean(np.asarray(band).reshape(end - y0, spec.width, c)[:y1 - y0, :w_out * f], eight_bit, False)
        # rows first, then columns: each sum over a contiguous axis (summing both axes at once is ~9x slower)
        tall = band.reshape((y1 - y0) // f, f, w_out * f * c).sum(axis=1, dtype=wide)
        sums = tall.reshape(-1, w_out, f, c).sum(axis=2)
        n = f * f
        out[y0 // f:y1 // f] = ((sums + n // 2) // n).astype(np.uint8) if eight_bit else (sums / n)
    return out


def write_png8(path: str, px: np.ndarray) -> None:
    """Write (h, w, c) uint8 pixels as a PNG, rows as given (atomically)."""
    import OpenImageIO as oiio

    h, w, c = px.shape
    _write_pixels(path, ".png", oiio.ImageSpec(w, h, c, oiio.UINT8), np.ascontiguousarray(px))


def convert_to_png(src: str, dst: str, *, exclusive: bool = False) -> None:
    """Any image OpenImageIO reads, as a PNG (8 or 16 bits; float data as 16 bits), atomically."""
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(src)
    # read the pixels now (ImageBuf reads lazily: a broken file would fail inside write, and its
    # message would be printed by OpenImageIO as a "pending error" instead of reaching the user)
    if buf.has_error or not buf.read(0, 0, True):
        msg = " ".join((buf.geterror() or oiio.geterror() or "cannot read the pixels").split())
        raise OSError(f"cannot read the texture: {msg.replace(src, os.path.basename(src))}")
    spec = buf.spec()
    if spec.format not in (oiio.UINT8, oiio.UINT16):
        buf = oiio.ImageBufAlgo.copy(buf, oiio.UINT16)  # float data: 16-bit PNG keeps most of it
    with atomic_output(dst, suffix=".png", exclusive=exclusive) as tmp:
        if not buf.write(tmp):
            raise OSError(f"{dst}: cannot write: {buf.geterror()}")


def channel_count(path: str) -> int:
    """How many channels an image file holds.  Raises ``OSError`` with OpenImageIO's message when
    it cannot open the file (the message is taken, so OpenImageIO does not print it at exit as a
    "pending error message")."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        msg = oiio.geterror() or "not an image OpenImageIO can read"
        raise OSError(" ".join(msg.split()).replace(path, os.path.basename(path)))
    try:
        return int(inp.spec().nchannels)
    finally:
        inp.close()
