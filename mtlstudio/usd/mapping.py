"""The MTL -> UsdPreviewSurface mapping, executable: the statement table's USD column read as the
rows for each input, the Ns <-> roughness formulas, and the value conversions both directions share.

The exporter (``export.py``) walks ``EXPORT_INPUTS`` and the importer (``importer.py``)
``IMPORT_INPUTS``; for each input the statements that feed it come from the table
(``rows_for``), so a new row with a ``Usd`` mapping is written and read back with no other
change, and a row without one is kept in ``customData``.
"""

from __future__ import annotations

import math
import os
import re

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import display_text
from mtlstudio.mtl.semantics import luminance
from mtlstudio.previewsurface import EXPORT_ORDER, IMPORT_ORDER

#: texture options -> how they map (docs/usd-mapping.md)
OPTION_MAPPING = {
    "s": "UsdTransform2d scale (u, v)", "o": "UsdTransform2d translation (u, v)",
    "clamp": "wrapS / wrapT clamp when on, else repeat", "bm": "normal scale x, y",
    "mm": "displacement bias and scale", "imfchan": "which output of the texture is connected",
}
ROUGHNESS_MODES = st.ROUGHNESS_MODES
#: image formats a usdz package may hold (the usdz specification: PNG, JPEG, OpenEXR)
USDZ_IMAGE_FORMATS = (".png", ".jpg", ".jpeg", ".exr")
#: the UsdPreviewSurface inputs in the order the exporter authors them (the order of the layer), and
#: the order the importer reads them back (the order of the MTL statements it writes): the schema's
EXPORT_INPUTS, IMPORT_INPUTS = EXPORT_ORDER, IMPORT_ORDER
#: the largest float32: USD's colours and floats are 32-bit, so an MTL value beyond it (Kd 1e300)
#: is written as this rather than as inf
FLT_MAX = 3.4028234663852886e38


_INDEX: dict = {}  # the table it was made from -> its rows grouped (made once per table)


def _index() -> dict:
    index = _INDEX.get("table")
    if index is None or index[0] is not st.STATEMENTS:
        rows = st.STATEMENTS
        groups = {"kept": tuple(r for r in rows if r.usd.rule == "kept" and r.form != st.NAME),
                  "metallic values": tuple(r.keyword for r in rows if r.usd.workflow == "metallic"
                                           and r.form != st.MAP)}
        for r in rows:
            if r.usd.rule != "kept":
                groups.setdefault(("input", r.usd.input), []).append(r)
            if r.usd.workflow:
                groups.setdefault(("workflow", r.usd.workflow), []).append(r)
        index = _INDEX["table"] = (rows, groups)
    return index[1]


def rows_for(inp: str) -> list[st.Statement]:
    """The statements the table maps to one UsdPreviewSurface input, in table order."""
    return _index().get(("input", inp), [])


def workflow_rows(workflow: str) -> list[st.Statement]:
    """The statements that belong to one workflow (``specular``: Ks, map_Ks; ``metallic``: Pm, Pr...)."""
    return _index().get(("workflow", workflow), [])


#: the rules that are a value or a texture of the input itself; the others have a formula each
GENERIC_RULES = ("colour", "float", "texture")
#: rule -> (the exporter's method, the importer's method) for the rules with a formula of their own
#: (``network.Network`` writes, ``importer._Reader`` reads); ``ns-map`` and ``opacity-map`` are the
#: textures the ``ns`` and ``opacity`` methods write and read with their values
FORMULA_RULES = {
    "specular": ("specular_color", "specular_to_ks"),
    "ns": ("roughness_from_ns", "roughness_to_ns"),
    "opacity": ("opacity", "opacity"),
    "displacement": ("displacement", "displacement"),
    "normal": ("normal", "normal"),
}
#: every rule a row of the statement table may name (tests/test_statements.py checks the table)
RULES = (*GENERIC_RULES, *FORMULA_RULES, "specular-map", "ns-map", "opacity-map", "kept")


def export_plan(workflow: str) -> tuple:
    """``(input, value row, texture row, special rules)`` for every input of ``EXPORT_INPUTS`` in one
    workflow, made once per table: the exporter's walk over the table for each material."""
    key = ("plan", workflow)
    index = _index()
    plan = index.get(key)
    if plan is None:
        plan = []
        for inp in EXPORT_INPUTS:
            rows = [r for r in rows_for(inp) if r.usd.workflow in ("", workflow)]
            value_row = next((r for r in rows if r.usd.rule in ("colour", "float")), None)
            tex_row = next((r for r in rows if r.usd.rule == "texture"), None)
            specials = tuple(dict.fromkeys(r.usd.rule for r in rows if r.usd.rule not in GENERIC_RULES))
            plan.append((inp, value_row, tex_row, specials))
        plan = index[key] = tuple(plan)
    return plan


def metallic_workflow(get) -> bool:
    """A material is written in the metallic workflow when it gives a value (not a map) of a row
    that belongs to it (Pm, Pr)."""
    return any(get(key) is not None for key in _index()["metallic values"])


# -- Ns <-> roughness ---------------------------------------------------------------------------
def _roughness(ns, mode, lum, sqrt, minimum, clip01):
    """The formulas, written once for numbers (``math``) and arrays (numpy); ``ns`` >= 0."""
    if mode == "blender":
        return clip01(1.0 - sqrt(minimum(ns, 1000.0) / 1000.0))
    if mode == "adobe":
        return sqrt(2.0 / (ns * lum + 2.0))
    return (2.0 / (ns + 2.0)) ** 0.25


def roughness_from_ns(ns, mode: str = "beckmann", ks=(1.0, 1.0, 1.0)):
    """UsdPreviewSurface roughness for a Phong exponent (a number, or a numpy array of them):
    ``beckmann`` (2/(Ns+2))^(1/4), ``blender`` 1 - sqrt(Ns/1000), ``adobe`` sqrt(2/(Ns lum(Ks)+2))."""
    if hasattr(ns, "shape"):  # a numpy array (numpy is imported only where arrays are used)
        import numpy as np

        return _roughness(np.maximum(ns, 0.0), mode, luminance(ks), np.sqrt, np.minimum,
                          lambda r: np.clip(r, 0.0, 1.0))
    return float(_roughness(max(float(ns), 0.0), mode, luminance(ks), math.sqrt, min,
                            lambda r: min(max(r, 0.0), 1.0)))


def ns_from_roughness(r: float, mode: str = "beckmann", ks=(1.0, 1.0, 1.0)) -> float:
    """The inverse of ``roughness_from_ns``."""
    r = min(max(float(r), 1e-6), 1.0)
    if mode == "blender":
        return (1.0 - r) ** 2 * 1000.0
    if mode == "adobe":
        return (2.0 / (r * r) - 2.0) / max(luminance(ks), 1e-6)
    return 2.0 / r ** 4 - 2.0


# -- Ks <-> specularColor -----------------------------------------------------------------------
#: ``--specular``: ``fitted`` (the default: chosen by measurement, benchmarks/fit_specular.py) or
#: ``literal`` (specularColor = Ks, as before)
SPECULAR_MODES = ("fitted", "literal")
#: the fitted mapping, specularColor = min(1, SPECULAR_GAIN Ks roughness^SPECULAR_EXPONENT): the
#: F0 whose GGX highlight (of the exported roughness) looks like Blinn-Phong's Ks (N.H)^Ns under the
#: studio rig; docs/usd-mapping.md gives its error
SPECULAR_GAIN = 4.47
SPECULAR_EXPONENT = 5.0
#: Blender's Principled "Specular" is its OBJ exporter's Ks: F0 = 0.08 x Specular
BLENDER_SPECULAR_F0 = 0.08


def specular_factor(roughness: float, mode: str = "fitted", blender: bool = False) -> float:
    """specularColor / Ks under a mapping (before the clamp to 1): ``blender`` 0.08, ``literal`` 1,
    ``fitted`` SPECULAR_GAIN roughness^SPECULAR_EXPONENT (roughness: as exported, 0.5 when the MTL
    has no Ns, USD's default)."""
    if blender:
        return BLENDER_SPECULAR_F0
    if mode == "literal":
        return 1.0
    r = min(max(float(roughness), 0.0), 1.0)
    return SPECULAR_GAIN * r ** SPECULAR_EXPONENT


def specular_from_ks(ks, roughness: float, mode: str = "fitted", blender: bool = False) -> tuple:
    """The specularColor written for Ks (each channel; at most 1 unless literal)."""
    k = specular_factor(roughness, mode, blender)
    if mode == "literal" and not blender:
        return tuple(float(c) for c in ks)
    return tuple(min(1.0, float(c) * k) for c in ks)


def ks_from_specular(f0, roughness: float, mode: str = "fitted", blender: bool = False) -> tuple:
    """The inverse of ``specular_from_ks`` (where it was not clamped)."""
    k = specular_factor(roughness, mode, blender)
    return tuple(float(c) / k if k > 0 else float(c) for c in f0)


# -- values -------------------------------------------------------------------------------------
def f32(x: float) -> float:
    return max(-FLT_MAX, min(FLT_MAX, float(x)))


def float32(x: float) -> float:
    """``x`` as a float attribute holds it: clamped to float32's range and rounded to float32."""
    import struct

    return struct.unpack("<f", struct.pack("<f", f32(x)))[0]


def numbers(v) -> tuple:
    """The numbers of a statement's value (a colour, a number, a texture's options)."""
    if hasattr(v, "rgb"):
        return tuple(v.rgb)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (v,)
    if hasattr(v, "options"):
        return tuple(x for o in v.options.values() if isinstance(o, tuple)
                     for x in o if isinstance(x, (int, float)) and not isinstance(x, bool))
    return ()


def rgb(v):
    return None if v is None else tuple(f32(c) for c in v.rgb)


def plain(v):
    """A statement's value as plain Python data for customData."""
    if hasattr(v, "rgb"):
        return [float(c) for c in v.rgb]
    if hasattr(v, "path"):
        return v.path
    return v if isinstance(v, (bool, int, float, str)) else str(v)


def usd_values(d: dict) -> dict:
    """Python values as scene-description values (colours as Vec3f, lists of text as string arrays)."""
    from pxr import Gf, Vt

    out = {}
    for k, v in d.items():
        if isinstance(v, list) and v and all(isinstance(x, str) for x in v):
            out[k] = Vt.StringArray(v)
        elif isinstance(v, list) and len(v) == 3:
            out[k] = Gf.Vec3f(*(f32(x) if isinstance(x, (int, float)) else x for x in v))
        else:
            out[k] = v
    return out


def keep_bytes(kept: dict, key: str, text: str) -> None:
    """Beside ``kept[key]`` (text for people: bytes that are not UTF-8 read as Latin-1), the exact
    bytes as hex under ``key + "_bytes"`` when the text is not UTF-8, so USD -> MTL writes them back
    byte for byte (a Latin-1 name must still match the OBJ's ``usemtl``)."""
    if display_text(text) != text:
        kept[key + "_bytes"] = text.encode("utf-8", "surrogateescape").hex()


def unkept_bytes(kept: dict) -> dict:
    """The inverse of ``keep_bytes`` over a customData dictionary: each ``<key>_bytes`` back in ``key``."""
    out = {}
    for k, v in kept.items():
        if k.endswith("_bytes") and isinstance(v, str):
            try:
                out[k[:-6]] = bytes.fromhex(v).decode("utf-8", "surrogateescape")
            except ValueError:
                pass
    return {**{k: v for k, v in kept.items() if not k.endswith("_bytes")}, **out}


def number_word(x) -> str:
    """A number as USD -> MTL writes it: the 7 significant digits float32 holds, shortest form."""
    from mtlstudio.mtl.values import format_number

    return format_number(round(float(x), 7))


def option_words(extra=(), scale=None, offset=None, clamp: bool = False) -> list[str]:
    """The texture options USD -> MTL writes for a UsdUVTexture, in its order: ``extra`` (the
    input's own: -imfchan, -bm, -mm), then -s and -o (u, v) where not the default, -clamp on."""
    words = list(extra)
    if scale is not None and tuple(scale)[:2] != (1.0, 1.0):
        words.append(f"-s {number_word(scale[0])} {number_word(scale[1])}")
    if offset is not None and tuple(offset)[:2] != (0.0, 0.0):
        words.append(f"-o {number_word(offset[0])} {number_word(offset[1])}")
    if clamp:
        words.append("-clamp on")
    return words


def round7(v):
    """USD stores float32: the 7 significant digits it holds, not its binary noise."""
    if isinstance(v, tuple):
        return tuple(round7(x) for x in v)
    if isinstance(v, float):
        return float(f"{v:.7g}")
    return v


# -- names --------------------------------------------------------------------------------------
def identifier(name: str, used: set) -> str:
    """A valid, unused prim name for an MTL name (``Tf.MakeValidIdentifier``, then ``_2``, ``_3``...)."""
    from pxr import Tf

    base = Tf.MakeValidIdentifier(display_text(name)) or "material"
    nexts = getattr(used, "nexts", None)  # (a UsedNames: where each base's numbering got to)
    cand, k = base, nexts.get(base, 2) if nexts is not None else 2
    while cand in used:
        cand = f"{base}_{k}"
        k += 1
    if nexts is not None:
        nexts[base] = k
    used.add(cand)
    return cand


class UsedNames(set):
    """The prim names taken in one scope, and where each base name's numbering got to, so that
    16,000 names that all map to ``x___`` take linear time, not quadratic (each would count
    ``x____2``, ``x____3``... from the start)."""

    def __init__(self, *args):
        super().__init__(*args)
        self.nexts: dict = {}


def file_ident(name: str) -> str:
    """A material name as part of a file name (baked textures)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", display_text(name)) or "material"


def stem(name: str) -> str:
    return os.path.splitext(os.path.basename(name))[0]
