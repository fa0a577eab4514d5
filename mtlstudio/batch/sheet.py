"""Contact sheets: a grid of the thumbnails a batch wrote, with a label under each.

The sheet is put together from the written files one row of cells at a time and written row by
row, so its memory does not grow with the number of materials (a 3000-material sheet holds one
row of cells, not 3000 tiles).  A label longer than its cell is cut to fit, with "..." at the end
(the file name keeps the whole name).  PNG, TIFF and JPEG sheets are composed in display (sRGB)
values over a grey background; an EXR sheet in linear light over a darker grey.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.fileio import atomic_output
from mtlstudio.images import image_format, output_spec

LABEL_COLOUR = (0.92, 0.92, 0.92, 1.0)
#: thumbnails rendered in this process are kept for their sheet up to this many bytes (then the
#: sheet reads the files back): memory stays bounded, and a sheet of a batch run here is quick
TILE_BUDGET = 128 * 2 ** 20
_TILES: dict = {}  # output path -> its display pixels (uint8, top row first)
_HELD = [0]  # the bytes _TILES holds


def remember(path: str, pixels: np.ndarray) -> None:
    """Keep a written thumbnail's pixels for the sheet, within ``TILE_BUDGET``."""
    if pixels.dtype == np.uint8 and _HELD[0] + pixels.nbytes <= TILE_BUDGET:
        _TILES[path] = pixels
        _HELD[0] += pixels.nbytes


def kept_bytes() -> int:
    """How many bytes of thumbnails are kept for sheets now."""
    return _HELD[0]


def forget_tiles() -> None:
    """Drop the kept thumbnails (a batch is over)."""
    _TILES.clear()
    _HELD[0] = 0


def _font(px: int):
    """OpenImageIO's DroidSans (what its text rendering uses) at ``px`` pixels, through Pillow
    (far quicker per label than ``ImageBufAlgo.render_text``: docs/benchmarks.md); Pillow's own
    font without it."""
    import OpenImageIO as oiio
    from PIL import ImageFont

    files = [f for f in oiio.get_string_attribute("font_file_list").split(";") if f.endswith("/DroidSans.ttf")]
    try:
        return ImageFont.truetype(files[0], px)
    except (IndexError, OSError):
        return ImageFont.load_default(size=px)


class Layout:
    """Where each cell, tile and label of a sheet of ``n`` thumbnails of ``size`` pixels goes."""

    def __init__(self, n: int, size: int):
        self.n, self.size = n, size
        self.cols = max(1, math.ceil(math.sqrt(n)))
        self.rows = math.ceil(n / self.cols) if n else 0
        self.label_h = max(14, size // 10)
        self.pad = max(4, size // 32)
        self.cw, self.ch = size + 2 * self.pad, size + self.label_h + 2 * self.pad
        self.font = _font(max(10, self.label_h - 4))
        self.width, self.height = self.cols * self.cw, self.rows * self.ch

    def fit(self, label: str) -> str:
        """The label, or its longest start that fits the cell followed by "..."."""
        room = self.cw - self.pad  # (the next cell's padding keeps labels apart)
        width = self.font.getlength
        if width(label) <= room:
            return label
        k = len(label) - 1
        lo, hi = 0, k  # the longest start + "..." that fits: between lo and hi characters
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if width(label[:mid] + "...") <= room:
                lo = mid
            else:
                hi = mid - 1
        return label[:lo] + "..."


def _tile(path: str, size: int, linear: bool) -> np.ndarray:
    """A written thumbnail, top row first: straight-alpha display RGBA (uint8) for PNG / TIFF /
    JPEG, premultiplied linear RGBA (float32) for EXR."""
    if linear:
        from mtlstudio.images import read_image

        return np.asarray(read_image(path).pixels[::-1], np.float32)  # (read_image: rows bottom-up)
    px = _TILES.pop(path, None)
    if px is not None:
        _HELD[0] -= px.nbytes
        if px.shape[-1] == 4:
            return px
    from PIL import Image

    with Image.open(path) as im:
        px = np.asarray(im.convert("RGBA"))
    if px.shape[:2] != (size, size):
        raise OSError(f"{path}: a thumbnail of {px.shape[1]}x{px.shape[0]} pixels, not {size}x{size}")
    return px


def _strip(layout: Layout, r: int, images: list[str], labels: list[str], linear: bool) -> np.ndarray:
    """One row of cells: the tiles over the background, and their labels."""
    from PIL import Image, ImageDraw

    L = layout
    count = min(L.cols, L.n - r * L.cols)
    cells = [(c * L.cw + L.pad, _tile(images[r * L.cols + c], L.size, linear)) for c in range(count)]
    if not linear:  # display values: composited and labelled by Pillow, in 8 bits
        strip = Image.new("RGBA", (L.width, L.ch), (89, 89, 89, 255))  # (0.35 grey)
        for x, t in cells:
            strip.alpha_composite(Image.fromarray(t, "RGBA"), (x, L.pad))
        draw = ImageDraw.Draw(strip)
        grey = round(LABEL_COLOUR[0] * 255)
        for c in range(count):
            draw.text((c * L.cw + L.pad, L.pad + L.size + L.label_h - 3), L.fit(labels[r * L.cols + c]),
                      fill=(grey, grey, grey, 255), font=L.font, anchor="ls")
        return np.asarray(strip)
    bg = 0.18  # linear light: premultiplied tiles over a darker grey, labels blended from a coverage mask
    strip = np.empty((L.ch, L.width, 4), np.float32)
    strip[..., :3] = bg
    strip[..., 3] = 1.0
    for x, t in cells:
        strip[L.pad:L.pad + L.size, x:x + L.size, :3] = t[..., :3] + bg * (1.0 - t[..., 3:4])
    top = L.pad + L.size
    mask = Image.new("L", (L.width, L.ch - top))
    draw = ImageDraw.Draw(mask)
    for c in range(count):
        draw.text((c * L.cw + L.pad, L.label_h - 3), L.fit(labels[r * L.cols + c]), fill=255, font=L.font,
                  anchor="ls")
    m = np.asarray(mask, np.float32)[..., None] / 255.0
    strip[top:, :, :3] = strip[top:, :, :3] * (1.0 - m) + LABEL_COLOUR[0] * m
    return strip


def write_sheet(path: str, images: list[str], labels: list[str], size: int) -> None:
    """A contact sheet of the thumbnail files ``images`` (all ``size`` pixels, one format) with
    ``labels``, written to ``path`` (its format follows the extension; EXR is linear) atomically,
    one row of cells at a time."""
    import OpenImageIO as oiio

    layout = Layout(len(images), size)
    linear = image_format(path) == "exr"
    spec = output_spec(path, layout.width, layout.height, 4, oiio.FLOAT if linear else oiio.UINT8)
    if image_format(path) == "png":
        spec.attribute("png:compressionLevel", 1)  # a large image written once: speed over size
    with atomic_output(path) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            raise OSError(f"{path}: cannot write: {oiio.geterror()}")
        try:
            for r in range(layout.rows):
                strip = _strip(layout, r, images, labels, linear)
                if image_format(path) == "jpg":
                    strip = np.ascontiguousarray(strip[..., :3])
                if not out.write_scanlines(r * layout.ch, (r + 1) * layout.ch, 0, strip):
                    raise OSError(f"{path}: cannot write: {out.geterror()}")
        finally:
            out.close()
