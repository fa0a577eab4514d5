"""What a UsdPreviewSurface preview draws: the inputs of one UsdPreviewSurface shader, as plain data.

``read_surface(shader)`` reads them from any USD material (values, and ``UsdUVTexture`` networks
with their ``UsdTransform2d``); ``usd/look.py`` makes them for an MTL material through the USD
exporter itself, so that the preview of an MTL material under ``--model usdpreviewsurface`` and
the preview of its exported USD are the same picture: what you see is what you export."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

#: UsdPreviewSurface's inputs the preview reads, with the specification's defaults
DEFAULTS = {
    "diffuseColor": (0.18, 0.18, 0.18), "emissiveColor": (0.0, 0.0, 0.0), "specularColor": (0.0, 0.0, 0.0),
    "useSpecularWorkflow": 0, "metallic": 0.0, "roughness": 0.5, "clearcoat": 0.0, "clearcoatRoughness": 0.01,
    "opacity": 1.0, "opacityThreshold": 0.0, "ior": 1.5, "occlusion": 1.0, "normal": (0.0, 0.0, 1.0),
}
#: the inputs that may be textured: colour inputs read rgb, the others one channel
TEXTURED = ("diffuseColor", "emissiveColor", "specularColor", "metallic", "roughness", "clearcoat",
            "clearcoatRoughness", "opacity", "occlusion", "normal")
COLOUR_INPUTS = ("diffuseColor", "emissiveColor", "specularColor", "normal")
_CHANNEL_WEIGHTS = {"r": (1.0, 0.0, 0.0, 0.0), "g": (0.0, 1.0, 0.0, 0.0), "b": (0.0, 0.0, 1.0, 0.0),
                    "a": (0.0, 0.0, 0.0, 1.0), "rgb": (1.0, 0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class TextureInput:
    """A ``UsdUVTexture`` feeding one input: ``texel * scale + bias`` at ``st * st_scale + st_offset``."""

    key: str  # the input it feeds
    path: str  # the image file, absolute
    channel: str  # "rgb" (colour inputs), or r / g / b / a
    srgb: bool  # sourceColorSpace sRGB (raw: linear)
    scale: tuple = (1.0, 1.0, 1.0, 1.0)
    bias: tuple = (0.0, 0.0, 0.0, 0.0)
    st_scale: tuple = (1.0, 1.0)
    st_offset: tuple = (0.0, 0.0)
    clamp: bool = False
    remap: None = None  # (what TextureLoader asks of a slot)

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


def _get(shader, name):
    i = shader.GetInput(name)
    return i.Get() if i and i.Get() is not None else None


def _texture_input(key, shader_input, anchor: str):
    """The ``TextureInput`` for a connected input, or None."""
    from pxr import UsdShade

    if not shader_input or not shader_input.HasConnectedSource():
        return None
    src = shader_input.GetConnectedSources()[0]
    if not src:
        return None
    tex = UsdShade.Shader(src[0].source.GetPrim())
    if tex.GetIdAttr().Get() != "UsdUVTexture":
        return None
    asset = _get(tex, "file")
    if asset is None:
        return None
    path = asset.resolvedPath or os.path.normpath(os.path.join(anchor, asset.path))
    out = src[0].sourceName
    channel = "rgb" if key in COLOUR_INPUTS else (out if out in ("r", "g", "b", "a") else "r")
    space = _get(tex, "sourceColorSpace")
    srgb = space == "sRGB" or (space in (None, "auto") and key in ("diffuseColor", "emissiveColor",
                                                                     "specularColor"))
    st_scale, st_offset = (1.0, 1.0), (0.0, 0.0)
    st = tex.GetInput("st")
    if st and st.HasConnectedSource():
        xf = UsdShade.Shader(st.GetConnectedSources()[0][0].source.GetPrim())
        if xf.GetIdAttr().Get() == "UsdTransform2d":
            s, t = _get(xf, "scale"), _get(xf, "translation")
            st_scale = tuple(float(x) for x in s) if s is not None else st_scale
            st_offset = tuple(float(x) for x in t) if t is not None else st_offset
    scale, bias = _get(tex, "scale"), _get(tex, "bias")
    return TextureInput(key, path, channel, srgb,
                        tuple(float(x) for x in scale) if scale is not None else (1.0, 1.0, 1.0, 1.0),
                        tuple(float(x) for x in bias) if bias is not None else (0.0, 0.0, 0.0, 0.0),
                        st_scale, st_offset, _get(tex, "wrapS") == "clamp")


def read_surface(shader, anchor: str, name: str = "surface") -> SurfaceInputs:
    """The inputs of a UsdPreviewSurface shader (``UsdShade.Shader``); texture paths that USD did
    not resolve are taken relative to ``anchor``."""
    values, textures = dict(DEFAULTS), {}
    for key in DEFAULTS:
        v = _get(shader, key)
        if v is not None:
            values[key] = tuple(float(x) for x in v) if hasattr(v, "__len__") else (int(v) if key ==
                                                                                    "useSpecularWorkflow" else float(v))
        if key in TEXTURED:
            t = _texture_input(key, shader.GetInput(key), anchor)
            if t is not None:
                textures[key] = t
    return SurfaceInputs(name, values, textures)


def surface_features(surf: SurfaceInputs, lights, settings) -> frozenset:
    """The feature set of the UsdPreviewSurface program for this surface and these lights."""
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
    return frozenset(f)
