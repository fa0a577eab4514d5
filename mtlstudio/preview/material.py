"""What the preview needs of an MTL material, as plain data.

``preview_material(mat)`` reads a ``Material`` view through the statement
table's defaults and the semantics of ``semantics.py``, and clamps what a
renderer cannot use (negative colours, non-finite numbers) with a warning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.semantics import LUMINANCE as RGB_LUMINANCE
from mtlstudio.mtl.semantics import convention as convention_of
from mtlstudio.mtl.semantics import effective_opacity, map_factor



@st.per_table
def preview_maps(rows) -> tuple:
    """The maps the preview samples (the statement table's preview column), in table order."""
    return tuple(r.keyword for r in rows if r.preview is not None and r.preview.feature)


@st.per_table
def preview_colours(rows) -> tuple:
    """The colours the preview reads, each with the map that multiplies it."""
    return tuple(r.keyword for r in rows if r.preview is not None and r.form == st.COLOR)

LUMINANCE = (*RGB_LUMINANCE, 0.0)
_CHANNEL_WEIGHTS = {"r": (1.0, 0.0, 0.0, 0.0), "g": (0.0, 1.0, 0.0, 0.0), "b": (0.0, 0.0, 1.0, 0.0),
                    "m": (0.0, 0.0, 0.0, 1.0), "l": LUMINANCE, "z": (1.0, 0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class MapSlot:
    """One texture as the preview samples it."""

    key: str  # map_Kd, bump...
    path: str  # as written in the MTL
    srgb: bool
    scale: tuple[float, float] = (1.0, 1.0)  # -s u v
    offset: tuple[float, float] = (0.0, 0.0)  # -o u v
    clamp: bool = False  # -clamp on: clamp to edge, else repeat
    bm: float = 1.0  # -bm, for bump and norm
    channel: str | None = None  # -imfchan, for scalar maps (None: alpha if any, else r)
    # how the texels are read before use: None as they are; "roughness": a roughness texture
    # (Blender's map_Ns) turned into the Ns multiplier (1 - t)^2 of Blender's Ns = 1000 (1 - r)^2
    remap: str | None = None
    # the factor statement was 0 0 0 (the map is used at full strength): when the file is missing
    # the factor as written (black) shows, as in the exported USD, not the map's neutral texel
    factor_black: bool = False

    def channel_weights(self, n_channels: int) -> tuple[float, float, float, float]:
        if self.channel is not None:
            return _CHANNEL_WEIGHTS[self.channel]
        if self.key == "map_d" and n_channels == 4:
            return _CHANNEL_WEIGHTS["m"]
        return _CHANNEL_WEIGHTS["r"]


@dataclass(frozen=True)
class PreviewMaterial:
    name: str = "default"
    Ka: tuple = (0.0, 0.0, 0.0)
    Kd: tuple = (0.8, 0.8, 0.8)
    Ks: tuple = (0.0, 0.0, 0.0)
    Ke: tuple = (0.0, 0.0, 0.0)
    Ns: float = 0.0
    opacity: float = 1.0
    illum: int = 2  # 0 unlit, 1 no specular, 2 full; 3..9 add reflection (REFLECTION), 10 is read as 2
    maps: dict = field(default_factory=dict)  # key -> MapSlot
    notes: tuple = ()  # warnings from reading it
    refl: tuple = ()  # ((type, MapSlot), ...): the refl statements (-type sphere, or cube_top ... cube_right)
    sharpness: float = 60.0

    @property
    def lighting(self) -> int:
        return min(self.illum, 2)

    @property
    def reflection(self) -> int:
        """0: no reflection term; 1: Ks x Ir; 2: with Fresnel (illum 5 and 7)."""
        return REFLECTION.get(self.illum, 0)


#: illum -> its reflection term (MTL spec: "reflection on" for 3 to 9, "Fresnel on" for 5 and 7)
REFLECTION = {3: 1, 4: 1, 5: 2, 6: 1, 7: 2, 8: 1, 9: 1}
#: what the preview still approximates of an illum model that reflects
APPROXIMATED = {4: "glass transparency", 6: "refraction", 7: "refraction", 9: "glass transparency",
                10: "shadows cast onto invisible surfaces"}
REFL_TYPES = ("sphere", "cube_top", "cube_bottom", "cube_front", "cube_back", "cube_left", "cube_right")


#: the largest colour component, Ns and texture-option magnitude the preview uses: beyond them a
#: value only overflows the GPU's float32 (Ks 3.4e38 under a light is inf, then NaN); they are far
#: past anything a material means (HDR emission of a few hundred, Ns of a few thousand)
COLOUR_LIMIT = 1e4
NS_LIMIT = 1e5
OPTION_LIMIT = 1e4


def _colour(v, default, what, notes):
    rgb = tuple(v.rgb) if v is not None else tuple(default)
    out = []
    for c in rgb:
        if not math.isfinite(c):
            notes.append(f"{what}: non-finite value replaced by 0")
            c = 0.0
        elif c < 0:
            notes.append(f"{what}: negative component {c:g} clamped to 0")
            c = 0.0
        elif c > COLOUR_LIMIT:
            notes.append(f"{what}: component {c:g} clamped to {COLOUR_LIMIT:g}")
            c = COLOUR_LIMIT
        out.append(float(c))
    return tuple(out)


def _limited(x: float, what: str, notes: list) -> float:
    """A texture option's number within +-OPTION_LIMIT (non-finite: 0)."""
    if not math.isfinite(x):
        notes.append(f"{what}: non-finite value replaced by 0")
        return 0.0
    if abs(x) > OPTION_LIMIT:
        notes.append(f"{what} {x:g} clamped to {math.copysign(OPTION_LIMIT, x):g}")
        return math.copysign(OPTION_LIMIT, x)
    return float(x)


#: Blender's specular exponent of roughness 0: Ns = BLENDER_NS_MAX (1 - roughness)^2
BLENDER_NS_MAX = 1000.0


def preview_material(mat, convention: str = "auto") -> PreviewMaterial:
    """Build the preview's view of a ``Material``.  ``convention`` (``mtl.semantics.convention``):
    under ``blender`` a ``map_Ns`` is a roughness texture, previewed as Blender's exponent of it."""
    notes: list[str] = []
    get = mat.get
    maps = {}
    for key in preview_maps():
        tm = get(key)
        if tm is None:
            continue
        s = [_limited(x, f"{key} -s", notes) for x in tm.option("s")[:2]]
        o = [_limited(x, f"{key} -o", notes) for x in tm.option("o")[:2]]
        chan = tm.options.get("imfchan")
        maps[key] = MapSlot(key, tm.path, st.BY_KEYWORD[key].colorspace == "srgb", (s[0], s[1]), (o[0], o[1]),
                            bool(tm.option("clamp")), _limited(float(tm.option("bm")), f"{key} -bm", notes), chan)
    colours = {}
    for key in preview_colours():
        v = get(key)
        c = _colour(v, st.BY_KEYWORD[key].default, key, notes)
        mkey = "map_" + key
        if mkey in maps:
            c, replaced = map_factor(c if v is not None else None)
            if replaced:
                notes.append(f"{key} is 0 0 0 next to {mkey}: the map is used at full strength")
                maps[mkey] = replace(maps[mkey], factor_black=True)
        colours[key] = c
    ns = get("Ns")
    ns = st.BY_KEYWORD["Ns"].default if ns is None else ns
    blender = convention_of(getattr(mat, "doc", None), convention) == "blender"
    if "map_Ns" in maps and blender:
        maps["map_Ns"] = replace(maps["map_Ns"], remap="roughness")
        ns = BLENDER_NS_MAX  # (Blender wrote Ns from the same roughness: the texture says it per texel)
    if not math.isfinite(ns) or ns < 0:
        notes.append(f"Ns {ns:g} clamped to 0")
        ns = 0.0
    elif ns > NS_LIMIT:
        notes.append(f"Ns {ns:g} clamped to {NS_LIMIT:g}")
        ns = NS_LIMIT
    illum = get("illum")
    illum = st.BY_KEYWORD["illum"].default if illum is None else illum
    if illum < 0:
        notes.append(f"illum {illum} read as 0")
        illum = 0
    if illum in APPROXIMATED:
        notes.append(f"illum {illum}: {APPROXIMATED[illum]} is not simulated"
                     + (" (the reflection is)" if illum in REFLECTION else ": the preview shows it as illum 2"))
    elif illum > 10:
        notes.append(f"illum {illum} is not an MTL illumination model: the preview shows it as illum 2")
    opacity, _ = effective_opacity(mat)
    notes += misleading(float(ns), colours["Ks"], min(int(illum), 2), float(opacity))
    sharp = get("sharpness")
    sharp = 60.0 if sharp is None or not math.isfinite(sharp) else min(max(float(sharp), 0.0), 1000.0)
    return PreviewMaterial(mat.display_name, colours["Ka"], colours["Kd"], colours["Ks"], colours["Ke"], float(ns),
                           float(opacity), int(illum), maps, tuple(notes),
                           () if blender else refl_slots(mat, notes), sharp)  # (Blender's refl: metallic)


def refl_slots(mat, notes: list) -> tuple:
    """The material's ``refl`` statements as ``(type, MapSlot)``: one sphere map, or cube faces
    (the last statement of each type wins; a ``refl`` without ``-type`` is a sphere map)."""
    found = {}
    for ln in mat.lines:
        if ln.key != "refl" or ln.value is None:
            continue
        tm = ln.value
        kind = str(tm.options.get("type") or "sphere").lower()
        if kind not in REFL_TYPES:
            notes.append(f"refl -type {kind}: not a reflection map type (sphere, cube_top ... cube_right); left out")
            continue
        found[kind] = MapSlot("refl", tm.path, True, clamp=True)
    if "sphere" in found and len(found) > 1:
        notes.append("refl: a sphere map and cube faces; the sphere map is used")
        return (("sphere", found["sphere"]),)
    return tuple(found.items())


def misleading(ns: float, ks, lighting: int, opacity: float) -> list[str]:
    """What would make the Blinn-Phong picture mislead (said by render, thumbs and the editor)."""
    notes = []
    if lighting >= 2 and max(ks) > 0 and ns == 0.0:
        notes.append("Ns 0 (written, or by default) with Ks above 0: Blinn-Phong with exponent 0 spreads the "
                     "highlight over the whole lit side (a flat white look); exporters (Blender, MeshLab) write Ns 0 "
                     "for a rough surface, which the USD export reads as roughness 1")
    elif lighting >= 2 and max(ks) > 0 and ns < 1.0:  # (looks the same: one real library writes Ns 0.5 174 times)
        notes.append(f"Ns {ns:g} (below 1) with Ks above 0: Blinn-Phong with an exponent under 1 spreads the "
                     "highlight over the whole lit side, as Ns 0 does (a flat white look); the USD export reads it "
                     "as nearly roughness 1")
    if opacity <= 0.0:
        notes.append("the material is invisible (opacity 0: d 0, or Tr 1 on a transparent illum); the preview "
                     "shows nothing")
    return notes


def sanitize_material(pm: PreviewMaterial) -> tuple[PreviewMaterial, list[str]]:
    """Clamp what a renderer cannot use in a ``PreviewMaterial`` built by hand (the API): negative,
    non-finite or huge colours and Ns, opacity, texture options.  ``preview_material`` output is
    already clean."""
    notes: list[str] = []
    changes = {}
    for key in ("Ka", "Kd", "Ks", "Ke"):
        c = getattr(pm, key)
        fixed = tuple(min(float(x), COLOUR_LIMIT) if math.isfinite(x) and x >= 0 else 0.0 for x in c)
        if fixed != tuple(c):
            notes.append(f"{key} {tuple(c)}: negative or non-finite components set to 0, large ones to "
                         f"{COLOUR_LIMIT:g}")
            changes[key] = fixed
    if not math.isfinite(pm.Ns) or not 0 <= pm.Ns <= NS_LIMIT:
        ns = NS_LIMIT if math.isfinite(pm.Ns) and pm.Ns > 0 else 0.0
        notes.append(f"Ns {pm.Ns}: set to {ns:g}")
        changes["Ns"] = ns
    if not math.isfinite(pm.opacity) or not 0.0 <= pm.opacity <= 1.0:
        o = 1.0 if not math.isfinite(pm.opacity) else min(max(pm.opacity, 0.0), 1.0)
        notes.append(f"opacity {pm.opacity}: set to {o:g}")
        changes["opacity"] = o
    maps = {}
    for key, slot in pm.maps.items():
        fixed_s = tuple(_limited(x, f"{key} -s", notes) for x in slot.scale)
        fixed_o = tuple(_limited(x, f"{key} -o", notes) for x in slot.offset)
        fixed_bm = _limited(slot.bm, f"{key} -bm", notes)
        if (fixed_s, fixed_o, fixed_bm) != (tuple(slot.scale), tuple(slot.offset), slot.bm):
            maps[key] = replace(slot, scale=fixed_s, offset=fixed_o, bm=fixed_bm)
    if maps:
        changes["maps"] = {**pm.maps, **maps}
    if not changes:
        return pm, notes
    return replace(pm, **changes), notes
