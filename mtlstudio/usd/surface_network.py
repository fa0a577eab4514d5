"""The one reader of a UsdPreviewSurface network, shared by the USD look (``read_surface``: what
the preview draws) and USD -> MTL (``usd/importer.py``): the value of an input, the
``UsdUVTexture`` connected to it and the ``UsdTransform2d`` feeding that texture's ``st``.

Real files are messy: a texture with no ``inputs:file`` (Blender writes one for every missing
image), a value of the wrong type, a connection to something that is not a texture.  Each reads as
"not there" (``None``), never as an error."""

from __future__ import annotations

import os

from mtlstudio.preview.surface import SurfaceInputs, TextureInput
from mtlstudio.previewsurface import BY_NAME, DEFAULTS, TEXTURED


def get(shader, name: str):
    """The value of ``inputs:<name>``, or None: also for an array-valued input (``color3f[]``) and,
    for a UsdPreviewSurface input, a value of another shape than the schema's (``float
    inputs:diffuseColor``): read as unset (``odd_inputs`` says which)."""
    i = shader.GetInput(name)
    if not i:
        return None
    v = i.Get()
    if v is None or _odd(name, i, v):
        return None
    return v


#: UsdUVTexture's vector inputs and their lengths (the specification's float4s)
TEXTURE_VECTORS = {"scale": 4, "bias": 4, "fallback": 4}


def _shader_id(shader_input):
    from pxr import UsdShade

    shader = UsdShade.Shader(shader_input.GetAttr().GetPrim())
    return shader.GetIdAttr().Get() if shader else None


def _odd(name: str, shader_input, value) -> bool:
    if shader_input.GetTypeName().isArray:
        return True
    if name in TEXTURE_VECTORS and _shader_id(shader_input) == "UsdUVTexture":
        # (a float2 inputs:scale: its values would be read as the wrong channels; UsdTransform2d's
        # float2 scale is its own)
        return not hasattr(value, "__len__") or len(value) != TEXTURE_VECTORS[name]
    schema = BY_NAME.get(name)
    if schema is None or shader_input.GetAttr().GetPrim().GetTypeName() != "Shader":
        return False
    vector = hasattr(value, "__len__") and not isinstance(value, str)
    if isinstance(schema.default, tuple):
        return not vector or len(value) != len(schema.default)
    return vector or isinstance(value, str)


def odd_inputs(shader) -> list[str]:
    """The UsdPreviewSurface inputs of ``shader`` whose values are not of the schema's shape (an
    array, a float where a colour belongs): ``name (type)`` each, for one warning."""
    out = []
    for i in shader.GetInputs():
        name = i.GetBaseName()
        v = i.Get()
        if name in BY_NAME and v is not None and _odd(name, i, v):
            out.append(f"{name} ({i.GetTypeName()})")
    return out


def connected_texture(shader_input):
    """``(UsdUVTexture shader, output name)`` connected to an input, or ``(None, None)``."""
    from pxr import UsdShade

    if not shader_input or not shader_input.HasConnectedSource():
        return None, None
    src = shader_input.GetConnectedSources()[0]
    if not src:
        return None, None
    s = UsdShade.Shader(src[0].source.GetPrim())
    return (s, src[0].sourceName) if s.GetIdAttr().Get() == "UsdUVTexture" else (None, None)


def _transform2d(tex):
    from pxr import UsdShade

    st = tex.GetInput("st")
    if st and st.HasConnectedSource():
        sources = st.GetConnectedSources()[0]
        xf = UsdShade.Shader(sources[0].source.GetPrim()) if sources else None
        if xf and xf.GetIdAttr().Get() == "UsdTransform2d":
            return xf
    return None


def st_transform(tex):
    """``(scale, translation)`` of the ``UsdTransform2d`` feeding a texture's ``st`` (each None
    where not authored, both None without one)."""
    xf = _transform2d(tex)
    return (get(xf, "scale"), get(xf, "translation")) if xf is not None else (None, None)


def st_rotation(tex) -> float:
    """The ``rotation`` (degrees, counter-clockwise) of the ``UsdTransform2d`` feeding ``st``; 0 without."""
    xf = _transform2d(tex)
    r = get(xf, "rotation") if xf is not None else None
    try:
        r = float(r) if r is not None else 0.0
    except (TypeError, ValueError):
        return 0.0
    return r if r == r and abs(r) < 1e9 else 0.0


#: UsdUVTexture's own fallback (the texel a viewer reads when the file cannot be read)
USD_FALLBACK = (0.0, 0.0, 0.0, 1.0)


def _floats(value, n: int, default: tuple) -> tuple:
    try:
        out = tuple(float(x) for x in value)
    except TypeError:  # (a scalar where a vector was meant)
        return default
    return out[:n] if len(out) >= n else default


def texture_input(key: str, shader_input, anchor: str) -> TextureInput | None:
    """The ``TextureInput`` for a connected input, or None (no texture, or one with no file)."""
    tex, out = connected_texture(shader_input)
    if tex is None:
        return None
    asset = get(tex, "file")
    if asset is None or not getattr(asset, "path", ""):
        return None
    path = asset.resolvedPath or os.path.normpath(os.path.join(anchor, asset.path))
    colour = BY_NAME[key].colour
    channel = "rgb" if colour else (out if out in ("r", "g", "b", "a") else "r")
    space = get(tex, "sourceColorSpace")
    srgb = space == "sRGB" or (space in (None, "auto") and BY_NAME[key].srgb)
    s, t = st_transform(tex)
    st_scale = _floats(s, 2, (1.0, 1.0)) if s is not None else (1.0, 1.0)
    st_offset = _floats(t, 2, (0.0, 0.0)) if t is not None else (0.0, 0.0)
    scale, bias, fb = get(tex, "scale"), get(tex, "bias"), get(tex, "fallback")
    return TextureInput(key, path, channel, srgb,
                        _floats(scale, 4, (1.0, 1.0, 1.0, 1.0)) if scale is not None else (1.0, 1.0, 1.0, 1.0),
                        _floats(bias, 4, (0.0, 0.0, 0.0, 0.0)) if bias is not None else (0.0, 0.0, 0.0, 0.0),
                        st_scale, st_offset, get(tex, "wrapS") == "clamp",
                        fallback=_floats(fb, 4, USD_FALLBACK) if fb is not None else USD_FALLBACK,
                        wrap=(_wrap(get(tex, "wrapS")), _wrap(get(tex, "wrapT"))), st_rotate=st_rotation(tex))


#: UsdUVTexture's wrap modes; ``useMetadata`` (the default) without metadata in the image is repeat
WRAPS = ("repeat", "clamp", "mirror", "black")


def _wrap(value) -> str:
    return value if value in WRAPS else "repeat"


def read_surface(shader, anchor: str, name: str = "surface") -> SurfaceInputs:
    """The inputs of a UsdPreviewSurface shader (``UsdShade.Shader``); texture paths that USD did
    not resolve are taken relative to ``anchor``."""
    values, textures = dict(DEFAULTS), {}
    for key in DEFAULTS:
        v = get(shader, key)
        if v is not None:
            values[key] = _value(key, v)
        if key in TEXTURED:
            t = texture_input(key, shader.GetInput(key), anchor)
            if t is not None:
                textures[key] = t
    odd = odd_inputs(shader)
    notes = (f"inputs {', '.join(odd)} are not of UsdPreviewSurface's types; read as unset",) if odd else ()
    return SurfaceInputs(name, values, textures, notes)


def _value(key: str, v):
    """A value read as the schema's type (one that does not fit it: the default)."""
    default = BY_NAME[key].default
    if isinstance(default, tuple):
        return _floats(v, 3, default)
    try:
        return int(v) if BY_NAME[key].type == "int" else float(v)
    except (TypeError, ValueError):
        return default


def material_prims(stage):
    """Every Material prim of a composed stage, those found only under instanceable prims too
    (through their instance proxies), each prototype's material once."""
    from pxr import Usd, UsdShade

    seen = set()
    for prim in stage.Traverse(Usd.TraverseInstanceProxies()):
        if not prim.IsA(UsdShade.Material):
            continue
        key = prim.GetPrimInPrototype().GetPath() if prim.IsInstanceProxy() else prim.GetPath()
        if key not in seen:
            seen.add(key)
            yield prim
