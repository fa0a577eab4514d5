"""What a UsdPreviewSurface preview draws: the inputs of one UsdPreviewSurface shader, as plain data
(read by UsdPreviewSurface's schema, ``mtlstudio/previewsurface.py``).

``usd.surface_network.read_surface(shader)`` reads them from any USD material (values, and
``UsdUVTexture`` networks with their ``UsdTransform2d``); ``usd/look.py`` makes them for an MTL
material through the USD exporter itself, so that the preview of an MTL material under ``--model
usdpreviewsurface`` and the preview of its exported USD are the same picture: what you see is what
you export.  Nothing here imports pxr."""

from __future__ import annotations

from dataclasses import dataclass, field

from mtlstudio.previewsurface import COLOUR_INPUTS, DEFAULTS

_CHANNEL_WEIGHTS = {"r": (1.0, 0.0, 0.0, 0.0), "g": (0.0, 1.0, 0.0, 0.0), "b": (0.0, 0.0, 1.0, 0.0),
                    "a": (0.0, 0.0, 0.0, 1.0), "rgb": (1.0, 0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class TextureInput:
    """A ``UsdUVTexture`` feeding one input: ``texel * scale + bias`` at ``rotate(st * st_scale) +
    st_offset`` (UsdTransform2d's order: scale, rotate by ``st_rotate`` degrees, translate)."""

    key: str  # the input it feeds
    path: str  # the image file, absolute
    channel: str  # "rgb" (colour inputs), or r / g / b / a
    srgb: bool  # sourceColorSpace sRGB (raw: linear)
    scale: tuple = (1.0, 1.0, 1.0, 1.0)
    bias: tuple = (0.0, 0.0, 0.0, 0.0)
    st_scale: tuple = (1.0, 1.0)
    st_offset: tuple = (0.0, 0.0)
    clamp: bool = False  # (both axes clamped: an MTL's -clamp on)
    remap: None = None  # (what TextureLoader asks of a slot)
    fallback: tuple | None = None  # the texel when the file cannot be read (UsdUVTexture inputs:fallback)
    wrap: tuple | None = None  # UsdUVTexture (wrapS, wrapT): repeat | clamp | mirror | black (None: from clamp)
    st_rotate: float = 0.0  # UsdTransform2d rotation, degrees counter-clockwise

    def st_matrix(self) -> tuple:
        """``(a, b, c, d)``: st' = (a st.x + c st.y, b st.x + d st.y) + st_offset -- the scale, then the rotation."""
        import math

        co, si = math.cos(math.radians(self.st_rotate)), math.sin(math.radians(self.st_rotate))
        sx, sy = self.st_scale
        return (co * sx, si * sx, -si * sy, co * sy)

    def st_of(self, uv):
        """The texture's st at mesh ``uv`` (n, 2): float64, as the shader computes it."""
        import numpy as np

        a, b, c, d = self.st_matrix()
        return np.stack([a * uv[:, 0] + c * uv[:, 1], b * uv[:, 0] + d * uv[:, 1]], axis=1) + np.asarray(self.st_offset)

    @property
    def wraps(self) -> tuple:
        """(wrapS, wrapT), each repeat, clamp, mirror or black."""
        return self.wrap if self.wrap is not None else ("clamp", "clamp") if self.clamp else ("repeat", "repeat")

    @property
    def gl_clamp(self) -> tuple:
        """Whether the GL texture clamps each axis (mirror and black are made in the shader, over a
        clamped texture)."""
        return tuple(w != "repeat" for w in self.wraps)

    def channel_weights(self, n_channels: int = 4) -> tuple:
        return _CHANNEL_WEIGHTS[self.channel]


@dataclass(frozen=True)
class SurfaceInputs:
    name: str = "surface"
    values: dict = field(default_factory=lambda: dict(DEFAULTS))  # input -> value (textured or not)
    textures: dict = field(default_factory=dict)  # input -> TextureInput
    notes: tuple = ()

    def value(self, key):
        return self.values.get(key, DEFAULTS[key])

    @property
    def has_alpha(self) -> bool:
        return self.value("opacity") < 1.0 or "opacity" in self.textures


def neutral_input(surf: SurfaceInputs, key: str) -> TextureInput:
    """An untextured input as a texture that gives its value: no file (a white texel), scale 0, the
    value as the bias (the all-features program reads every input through a texture)."""
    v = surf.value(key)
    bias = (*v, 0.0) if isinstance(v, tuple) else (float(v), 0.0, 0.0, 0.0)
    return TextureInput(key, "", "rgb" if key in COLOUR_INPUTS else "r", False, (0.0, 0.0, 0.0, 0.0), bias)


#: UsdUVTexture's wrap modes as the shader's u_wrap_<input> numbers
WRAP_CODES = {"repeat": 0.0, "clamp": 0.0, "mirror": 2.0, "black": 3.0}


def surface_features(surf: SurfaceInputs, lights, settings, environment=None) -> frozenset:
    """The feature set of the UsdPreviewSurface program for this surface, these lights and this
    environment (``HAS_ENV``: the split sum)."""
    from mtlstudio.preview.scene import DIRECTIONAL, POINT, SPOT

    f = {"SHADING_FLAT" if settings.shading == "flat" else "SHADING_PHONG"}
    if getattr(settings, "precision", "highp") == "mediump":
        f.add("PRECISION_MEDIUMP")
    counts = {t: sum(1 for lt in lights if lt.type == t) for t in (DIRECTIONAL, POINT, SPOT)}
    f |= {f"NUM_DIR={counts[DIRECTIONAL]}", f"NUM_POINT={counts[POINT]}", f"NUM_SPOT={counts[SPOT]}"}
    if any(not lt.trivial_attenuation for lt in lights):
        f.add("HAS_ATTENUATION")
    if surf.has_alpha or surf.value("opacityThreshold") > 0.0:
        f.add("HAS_ALPHA")
    if surf.value("opacityThreshold") > 0.0:
        f.add("HAS_THRESHOLD")
    f |= {f"TEX_{k.upper()}" for k in surf.textures}
    if any(w in ("mirror", "black") for t in surf.textures.values() for w in t.wraps):
        f.add("TEX_WRAP")  # (mirror and black wrap modes: a few instructions only where used)
    if environment is not None:
        f.add("HAS_ENV")
    return frozenset(f)


#: the largest colour component or texture scale / bias the preview uses (as material.COLOUR_LIMIT)
SURFACE_LIMIT = 1e4
#: inputs whose values mean something only within [0, 1] (the specification's ranges)
UNIT_INPUTS = ("metallic", "roughness", "clearcoat", "clearcoatRoughness", "opacity", "opacityThreshold",
               "occlusion")


def _clean_number(x, low, high, what, notes) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        notes.append(f"{what}: not a number; 0 used")
        return 0.0
    if x != x or x in (float("inf"), float("-inf")):
        notes.append(f"{what}: non-finite value {x}; 0 used" if x != x else f"{what}: {x} clamped to "
                     f"{high if x > 0 else low:g}")
        return 0.0 if x != x else (high if x > 0 else low)
    if not low <= x <= high:
        notes.append(f"{what} {x:g} clamped to {min(max(x, low), high):g}")
    return min(max(x, low), high)


def sanitize_surface(surf: SurfaceInputs) -> tuple[SurfaceInputs, list[str]]:
    """What the GPU cannot use clamped, with a note for each change (as the Blinn-Phong path does):
    non-finite values, colours below 0 or above ``SURFACE_LIMIT`` (``diffuseColor 1e300`` would be
    Inf pixels, NaN a black surface with no word), [0, 1] inputs outside it, ior outside (0, 1e4],
    non-finite texture scales, biases and st transforms."""
    from dataclasses import replace

    notes: list[str] = []
    values = {}
    for key, v in surf.values.items():
        if key not in DEFAULTS:
            values[key] = v
        elif isinstance(DEFAULTS[key], tuple):
            low = -1.0 if key == "normal" else 0.0
            values[key] = tuple(_clean_number(c, low, SURFACE_LIMIT, key, notes) for c in v)
        elif key == "useSpecularWorkflow":
            values[key] = v
        elif key in UNIT_INPUTS:
            values[key] = _clean_number(v, 0.0, 1.0, key, notes)
        elif key == "ior":
            values[key] = _clean_number(v, 1e-3, SURFACE_LIMIT, key, notes)
        else:
            values[key] = _clean_number(v, -SURFACE_LIMIT, SURFACE_LIMIT, key, notes)
    textures = {}
    for key, t in surf.textures.items():
        fixed = {name: tuple(_clean_number(c, -SURFACE_LIMIT, SURFACE_LIMIT, f"{key} texture {name}", notes)
                             for c in getattr(t, name)) for name in ("scale", "bias", "st_scale", "st_offset")}
        textures[key] = replace(t, **fixed) if any(fixed[n] != tuple(getattr(t, n)) for n in fixed) else t
    if not notes:
        return surf, []
    return SurfaceInputs(surf.name, values, textures, surf.notes), list(dict.fromkeys(notes))
