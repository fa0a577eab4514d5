"""Colours as the editor shows them: MTL colours are linear and the number fields show the values
the file holds (as Blender's RGB fields do); the swatch and its picker (with its hex field) are in
display (sRGB) terms, so a hex an artist types (``#808080``) looks like that hex in the preview,
and what is stored is linear.  Components above 1 (HDR emission) are shown as they are (the curve
meets the identity at 1)."""

from __future__ import annotations

#: significant digits of a stored component: what a picker drag means, not its float noise
DIGITS = 5

TOOLTIP = ("the numbers are the file's own linear values; the swatch and its picker (and hex) are as the colour "
           "looks on screen, sRGB (so #808080 in the picker is 0.2159 in the file)")


def rounded(x: float) -> float:
    return float(f"{x:.{DIGITS}g}")


def to_display(rgb) -> list[float]:
    """Linear MTL components to what the swatch shows."""
    from mtlstudio.images import linear_to_srgb

    return [float(linear_to_srgb(c)) if c <= 1.0 else float(c) for c in rgb]


def from_display(shown) -> tuple[float, ...]:
    """What the swatch was set to, back to linear components (``DIGITS`` significant digits)."""
    from mtlstudio.images import srgb_to_linear

    return tuple(rounded(float(srgb_to_linear(max(c, 0.0))) if c <= 1.0 else float(c)) for c in shown)
