"""What an MTL material means, beyond its literal statements.

The rules (also in ``docs/mtl-semantics.md``):

* ``Kd 0.5`` is (0.5, 0.5, 0.5) -- done by the colour parser.
* Effective opacity is ``d``, else ``1 - Tr``; when both are present ``d``
  wins, with a ``d-and-tr`` warning.
* ``Tr 1`` (or more) without ``d`` on an opaque illum model (0-2, or no
  illum) is the MeshLab / 3ds Max convention, where ``Tr`` means ``d``: it is
  read as opaque, with a ``tr-opaque`` warning.  ``d 0`` on such a model is
  read the same way (opaque, ``d-opaque``).  A material is never made
  invisible silently: an effective opacity of 0 gives an ``invisible``
  warning.
"""

from __future__ import annotations

import re

#: Rec. 709 luminance weights: the ``l`` channel of ``-imfchan``, the brightness of a colour
LUMINANCE = (0.2126, 0.7152, 0.0722)


def luminance(rgb) -> float:
    return LUMINANCE[0] * rgb[0] + LUMINANCE[1] * rgb[1] + LUMINANCE[2] * rgb[2]


def map_factor(rgb) -> tuple[tuple[float, float, float], bool]:
    """What a colour map (``map_Kd``...) is multiplied by, given its statement's colour (``Kd``) or
    None: the colour, or 1 1 1 when there is none or it is black (Maya writes ``Kd 0 0 0`` next to
    ``map_Kd``: the map alone, at full strength).  Returns ``(rgb, replaced)``: ``replaced`` says a
    black colour was given and is not used."""
    if rgb is None:
        return (1.0, 1.0, 1.0), False
    if max(rgb) == 0.0:
        return (1.0, 1.0, 1.0), True
    return tuple(rgb), False


def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


def effective_opacity(mat) -> tuple[float, list[tuple[str, str, object]]]:
    """``(opacity, notes)`` for a ``Material``; a note is ``(code, message, line)``."""
    notes = []
    d_line = mat.find_line("d")
    tr_line = mat.find_line("Tr")
    d = d_line.value if d_line is not None else None
    tr = tr_line.value if tr_line is not None else None
    illum = mat.get("illum")
    opaque_model = illum is None or 0 <= illum <= 2  # (no transparency in these illumination models)
    if d is not None and d.factor <= 0.0 and opaque_model:
        opacity = 1.0  # an exporter's d 0 on an opaque model (read as Tr 1 is)
        notes.append(("d-opaque", f"d {d.factor:g} on illum {illum if illum is not None else '(none)'} read as "
                                  "opaque (the illumination model has no transparency; an exporter wrote d 0 for "
                                  "opaque); use illum 4 with d 0 for an invisible material", d_line))
    elif d is not None:
        opacity = _clamp01(d.factor)
        if tr is not None and abs(d.factor - (1.0 - tr)) > 1e-6:  # (3ds Max writes both, agreeing: no word)
            notes.append(("d-and-tr", f"material '{mat.display_name}' has both d ({d.factor:g}) and Tr ({tr:g}), "
                                      f"which disagree; d wins", tr_line))
    elif tr is not None:
        if tr >= 1.0 and opaque_model:
            opacity = 1.0
            notes.append(("tr-opaque", f"Tr {tr:g} on illum {illum if illum is not None else '(none)'} "
                                       "read as opaque (the MeshLab / 3ds Max convention, Tr = d); "
                                       "write d for an explicit opacity", tr_line))
        else:
            opacity = _clamp01(1.0 - tr)
    else:
        opacity = 1.0
    if opacity <= 0.0:
        src = d_line if d is not None else tr_line
        notes.append(("invisible", f"material '{mat.display_name}' is fully transparent (opacity 0)", src))
    return opacity, notes


# -- conventions --------------------------------------------------------------------------------
#: how a file's maps are meant: ``spec`` (the MTL specification: ``map_Ns`` multiplies Ns, ``refl``
#: is a reflection map) or ``blender`` (Blender's OBJ exporter: ``map_Ns`` is its roughness texture,
#: ``refl`` its metallic texture, Ns = 1000 (1 - roughness)^2); ``auto`` picks from the header
CONVENTIONS = ("auto", "spec", "blender")

_BLENDER_HEADER = re.compile(r"#\s*Blender\b.*\bMTL\b", re.I)


def written_by_blender(doc) -> bool:
    """Whether the file's header says Blender wrote it (``# Blender 4.2.0 MTL File: 'x.blend'``,
    ``# Blender MTL File: 'None'``): a comment among its first five lines."""
    for ln in doc.lines[:5]:
        if _BLENDER_HEADER.match(ln.raw.lstrip("\ufeff \t")):
            return True
    return False


def convention(doc, requested: str = "auto") -> str:
    """``spec`` or ``blender``: the one asked for, or for ``auto`` the one the header says."""
    if requested != "auto":
        return requested
    return "blender" if doc is not None and written_by_blender(doc) else "spec"
