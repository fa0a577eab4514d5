"""Contact sheets: a grid of thumbnails with a label under each."""

from __future__ import annotations

import numpy as np


# -- contact sheets ------------------------------------------------------------------------
def contact_sheet(tiles: list, labels: list[str], size: int, *, linear: bool) -> np.ndarray:
    """A grid of tiles with a label under each; float (linear, premultiplied) for EXR, else uint8 sRGB."""
    import OpenImageIO as oiio

    n = len(tiles)
    cols = max(1, int(np.ceil(np.sqrt(n))))
    rows = int(np.ceil(n / cols))
    label_h = max(14, size // 10)
    pad = max(4, size // 32)
    cw, ch = size + 2 * pad, size + label_h + 2 * pad
    bg = 0.18 if linear else 0.35
    sheet = oiio.ImageBuf(oiio.ImageSpec(cols * cw, rows * ch, 4, oiio.FLOAT))
    oiio.ImageBufAlgo.fill(sheet, (bg, bg, bg, 1.0))
    canvas = np.array(sheet.get_pixels(oiio.FLOAT))
    for k, tile in enumerate(tiles):
        r, c = divmod(k, cols)
        t = np.asarray(tile, np.float32)
        if not linear:
            t = t / 255.0
            rgb, a = t[..., :3], t[..., 3:4]
            t = np.concatenate([rgb * a + bg * (1 - a), np.ones_like(a)], axis=-1)
        else:
            t = np.concatenate([t[..., :3] + bg * (1 - t[..., 3:4]), np.ones_like(t[..., 3:4])], axis=-1)
        y, x = r * ch + pad, c * cw + pad
        canvas[y:y + size, x:x + size] = t
    sheet.set_pixels(oiio.ROI(0, cols * cw, 0, rows * ch, 0, 1, 0, 4), canvas)
    font = max(10, label_h - 4)
    for k, label in enumerate(labels):
        r, c = divmod(k, cols)
        text = label if len(label) <= 2 * size // font + 4 else label[: 2 * size // font + 1] + "..."
        oiio.ImageBufAlgo.render_text(sheet, c * cw + pad, r * ch + pad + size + label_h - 3, text, font,
                                      "", (0.92, 0.92, 0.92, 1.0))
    out = np.array(sheet.get_pixels(oiio.FLOAT))
    if linear:
        return out
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)


def write_sheet(path: str, pixels: np.ndarray):
    """Write a contact sheet: uint8 display pixels as they are, float pixels as linear EXR."""
    from mtlstudio.images import srgb_to_linear, write_image

    if pixels.dtype == np.uint8:
        # write_image takes linear premultiplied data: undo the sRGB encoding exactly enough for 8 bits
        lin = np.asarray(pixels, np.float64) / 255.0
        rgb = srgb_to_linear(lin[..., :3])
        write_image(path, np.concatenate([rgb, lin[..., 3:4]], axis=-1))
    else:
        write_image(path, pixels)
