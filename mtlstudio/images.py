"""Writing rendered images with OpenImageIO.

Renders are linear, premultiplied RGBA float.  EXR keeps exactly that (linear
float RGBA, alpha = coverage, HDR values kept).  PNG, TIFF and JPEG are
display images: colour is un-premultiplied, clamped to [0, 1] and
sRGB-encoded; JPEG has no alpha, so it gets the image over black.
Every file is written to a temporary name and renamed into place.
"""

from __future__ import annotations

import os

import numpy as np

from mtlstudio.fileio import atomic_output

FORMATS = {".png": "png", ".exr": "exr", ".jpg": "jpg", ".jpeg": "jpg", ".tif": "tif", ".tiff": "tif"}


def linear_to_srgb(c):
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
        spec = oiio.ImageSpec(w, h, 4, oiio.FLOAT)
        spec.attribute("compression", "zip")
    else:
        pixels = rgba if rgba.dtype == np.uint8 else display_pixels(rgba, alpha=fmt != "jpg")
        spec = oiio.ImageSpec(w, h, pixels.shape[2], oiio.UINT8)
        if fmt != "jpg":
            spec.attribute("oiio:UnassociatedAlpha", 1)  # the alpha is straight already
        if fmt == "png":
            # zlib level 3 and no row filter: 5x faster to write than the defaults (level 6, adaptive
            # filters) for a rendered 256 x 256 image, files about 40% larger
            spec.attribute("png:compressionLevel", 3)
            spec.attribute("png:filter", 8)
        if fmt == "jpg":
            spec.attribute("Compression", "jpeg:95")
    spec.attribute("Software", "mtlstudio")
    spec.attribute("DateTime", "")  # same input, same bytes
    with atomic_output(path) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            raise OSError(f"{path}: cannot write: {oiio.geterror()}")
        ok = out.write_image(pixels)
        out.close()
        if not ok:
            raise OSError(f"{path}: cannot write: {oiio.geterror()}")
