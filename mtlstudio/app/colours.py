"""Colours as the editor shows them: MTL colours are linear, the preview is sRGB-encoded, so a
swatch, its numbers and its hex field are in display (sRGB) terms and what is stored is linear.
A hex an artist types (``#808080``) then looks like that hex in the preview.  Components above 1
(HDR emission) are shown as they are (the curve meets the identity at 1)."""

from __future__ import annotations

#: significant digits of a stored component: what a picker drag means, not its float noise
DIGITS = 5

TOOLTIP = ("shown as it looks on screen (sRGB); stored in the MTL as linear values, as MTL colours are "
           "(so #808080 here is Kd 0.2159)")


def _rounded(x: float) -> float:
    return float(f"{x:.{DIGITS}g}")


def to_display(rgb) -> list[float]:
    """Linear MTL components to what the swatch shows."""
    from mtlstudio.images import linear_to_srgb

    return [float(linear_to_srgb(c)) if c <= 1.0 else float(c) for c in rgb]


def from_display(shown) -> tuple[float, ...]:
    """What the swatch was set to, back to linear components (``DIGITS`` significant digits)."""
    from mtlstudio.images import srgb_to_linear

    return tuple(_rounded(float(srgb_to_linear(max(c, 0.0))) if c <= 1.0 else float(c)) for c in shown)
