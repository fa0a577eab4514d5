"""MTL -> USD: UsdPreviewSurface materials, authored through the Sdf layer API.

Layout (the usdzconvert convention): ``/<Asset>`` an Xform, the default prim, of kind
``component``; ``upAxis`` Y and ``metersPerUnit`` 1 authored; materials under
``/<Asset>/Materials/<name>`` with the MTL name kept as ``displayName`` when the identifier
differs; per material one ``UsdPreviewSurface`` wired to ``outputs:surface`` and one
``UsdPrimvarReader_float2`` reading ``st``.  The mapping of each statement is the ``USD`` table
of ``USD_MAPPING`` below, and docs/usd-mapping.md is generated from it.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field

import numpy as np

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import display_text
from mtlstudio.mtl.semantics import effective_opacity

#: statement -> (UsdPreviewSurface input or "customData", how): read from the statement table's rows
USD_MAPPING: dict[str, tuple[str, str]] = {row.keyword: row.usd for row in st.STATEMENTS if row.usd}
#: texture options -> how they map
OPTION_MAPPING = {
    "s": "UsdTransform2d scale (u, v)", "o": "UsdTransform2d translation (u, v)",
    "clamp": "wrapS / wrapT clamp when on, else repeat", "bm": "normal scale x, y",
    "mm": "displacement bias and scale", "imfchan": "which output of the texture is connected",
}
ROUGHNESS_MODES = st.ROUGHNESS_MODES
#: image formats a usdz package may hold (the usdz specification: PNG, JPEG, OpenEXR)
USDZ_IMAGE_FORMATS = (".png", ".jpg", ".jpeg", ".exr")


def roughness_from_ns(ns: float, mode: str = "beckmann", ks=(1.0, 1.0, 1.0)) -> float:
    ns = max(float(ns), 0.0)
    if mode == "blender":
        return float(min(max(1.0 - math.sqrt(min(ns, 1000.0) / 1000.0), 0.0), 1.0))
    if mode == "adobe":
        lum = 0.2126 * ks[0] + 0.7152 * ks[1] + 0.0722 * ks[2]
        return float(math.sqrt(2.0 / (ns * lum + 2.0)))
    return float((2.0 / (ns + 2.0)) ** 0.25)


def ns_from_roughness(r: float, mode: str = "beckmann", ks=(1.0, 1.0, 1.0)) -> float:
    """The inverse of ``roughness_from_ns``."""
    r = min(max(float(r), 1e-6), 1.0)
    if mode == "blender":
        return (1.0 - r) ** 2 * 1000.0
    if mode == "adobe":
        lum = max(0.2126 * ks[0] + 0.7152 * ks[1] + 0.0722 * ks[2], 1e-6)
        return (2.0 / (r * r) - 2.0) / lum
    return 2.0 / r ** 4 - 2.0


@dataclass
class Report:
    materials: int = 0
    warnings: list[str] = field(default_factory=list)
    kept: dict = field(default_factory=dict)  # material -> [statements kept in customData]
    errors: list[str] = field(default_factory=list)


def _identifier(name: str, used: set) -> str:
    from pxr import Tf

    base = Tf.MakeValidIdentifier(display_text(name)) or "material"
    cand, k = base, 2
    while cand in used:
        cand = f"{base}_{k}"
        k += 1
    used.add(cand)
    return cand


class _Author:
    """Writes one material network into an Sdf layer."""

    def __init__(self, layer, out_dir: str, resolver, report: Report, roughness: str, assets: dict):
        from pxr import Gf, Sdf

        self.Sdf, self.Gf, self.T = Sdf, Gf, Sdf.ValueTypeNames
        self.layer, self.out_dir, self.resolver, self.report = layer, out_dir, resolver, report
        self.roughness = roughness
        self.assets = assets  # texture file on disk -> asset path written
        self.staged_stems: set = set()  # names (lower case, no extension) taken in a usdz's textures/

    # -- Sdf helpers ------------------------------------------------------------------------
    def prim(self, parent, name, type_name):
        Sdf = self.Sdf
        return Sdf.PrimSpec(parent, name, Sdf.SpecifierDef, type_name)

    def attr(self, prim, name, type_name, value=None, *, uniform=False):
        Sdf = self.Sdf
        a = Sdf.AttributeSpec(prim, name, type_name, Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying)
        if value is not None:
            a.default = value
        return a

    def connect(self, attr, path):
        attr.connectionPathList.explicitItems.append(path)

    # -- the network ------------------------------------------------------------------------
    def material(self, parent, ident, mat):
        Gf, T = self.Gf, self.T
        m = self.prim(parent, ident, "Material")
        if ident != display_text(mat.name):
            m.SetInfo("displayName", display_text(mat.name))
        shader = self.prim(m, "PreviewSurface", "Shader")
        self.attr(shader, "info:id", T.Token, "UsdPreviewSurface", uniform=True)
        out = self.attr(shader, "outputs:surface", T.Token)
        self.connect(self.attr(m, "outputs:surface", T.Token), out.path)
        reader = self.prim(m, "stReader", "Shader")
        self.attr(reader, "info:id", T.Token, "UsdPrimvarReader_float2", uniform=True)
        self.attr(reader, "inputs:varname", T.String, "st")
        st_out = self.attr(reader, "outputs:result", T.Float2)
        self.m, self.shader, self.st_out, self.mat = m, shader, st_out, mat
        kept: dict = {"mtl_name": display_text(mat.name)}

        # one pass over the material's lines (the last of a repeated statement wins, as for look-ups)
        lines = {ln.key: ln for ln in mat.lines if ln.key is not None and ln.value is not None}
        values = {key: ln.value for key, ln in lines.items()}
        get = values.get
        if any(abs(x) > FLT_MAX for v in values.values() for x in _numbers(v)):
            self.report.warnings.append(f"material '{display_text(mat.name)}': values beyond float32 are written as "
                                        f"+-{FLT_MAX:.7g}")
        ks = _rgb(get("Ks"))
        metallic = get("Pm") is not None or get("Pr") is not None
        colour_inputs = (("diffuseColor", "Kd", "map_Kd"), ("emissiveColor", "Ke", "map_Ke"))
        if not metallic:
            colour_inputs += (("specularColor", "Ks", "map_Ks"),)
        for inp, key, mkey in colour_inputs:
            value = _rgb(get(key))
            tex = self.texture(mkey, get(mkey), "sRGB", "rgb", scale=value, factor_key=key, kept=kept)
            if tex is not None or value is not None:
                a = self.attr(shader, f"inputs:{inp}", T.Color3f)
                if tex is not None:
                    self.connect(a, tex)
                else:
                    a.default = Gf.Vec3f(*value)
        authored = set()
        if metallic:
            self.attr(shader, "inputs:useSpecularWorkflow", T.Int, 0)
            for inp, key, mkey in (("metallic", "Pm", "map_Pm"), ("roughness", "Pr", "map_Pr")):
                v = get(key)
                tex = self.texture(mkey, get(mkey), "raw", "r", kept=kept)
                if tex is not None or v is not None:
                    authored.add(inp)
                    a = self.attr(shader, f"inputs:{inp}", T.Float)
                    if tex is not None:
                        self.connect(a, tex)
                    else:
                        a.default = _f32(v)
            if get("Ks") is not None:
                kept["Ks"] = list(ks)
        elif get("Ks") is not None or get("map_Ks") is not None:
            self.attr(shader, "inputs:useSpecularWorkflow", T.Int, 1)
        if "roughness" not in authored:  # no Pr nor a readable map_Pr: from Ns
            ns = get("Ns")
            rough_tex = self.baked_roughness(get("map_Ns"), ns, ks, kept)
            if rough_tex is not None or ns is not None:
                a = self.attr(shader, "inputs:roughness", T.Float)
                if rough_tex is not None:
                    self.connect(a, rough_tex)
                else:
                    a.default = roughness_from_ns(ns, self.roughness, ks or (1.0, 1.0, 1.0))
        if get("d") is not None or get("Tr") is not None or get("map_d") is not None:
            opacity = effective_opacity(mat)[0]
            dmap = get("map_d")
            chan = None
            if dmap is not None:
                c = dmap.options.get("imfchan")
                chan = "a" if c == "m" else "r" if c in ("l", "r", "g", "b", "z") else None
            tex = self.texture("map_d", dmap, "raw", chan or "auto", scale=(opacity,) * 3, kept=kept)
            a = self.attr(shader, "inputs:opacity", T.Float)
            if tex is not None:
                self.connect(a, tex)
            else:
                a.default = _f32(opacity)
        for inp, key in (("ior", "Ni"), ("clearcoat", "Pc"), ("clearcoatRoughness", "Pcr")):
            if get(key) is not None:
                self.attr(shader, f"inputs:{inp}", T.Float, _f32(get(key)))
        disp = get("disp")
        if disp is not None:
            base, gain = (_f32(x) for x in disp.option("mm"))
            tex = self.texture("disp", disp, "raw", "r", scale=(gain,) * 3, bias=(base,) * 3, kept=kept)
            if tex is not None:
                self.connect(self.attr(shader, "inputs:displacement", T.Float), tex)
        normal = self.normal_map(get("norm"), get("bump"), kept)
        if normal is not None:
            self.connect(self.attr(shader, "inputs:normal", T.Normal3f), normal)
        for key in ("illum", "Ka", "Tf", "sharpness", "Ps", "aniso", "anisor", "map_aat"):
            v = get(key)
            if v is not None:  # a colour given as spectral or xyz: as written
                text = lines[key].text
                spelled = key in ("Ka", "Tf") and text.split(None, 1)[0].lower() in ("spectral", "xyz")
                kept[key] = display_text(text) if spelled else _plain(v)
        for key in ("map_Ka", "decal", "refl", "map_Ps"):
            v = get(key)
            if v is not None:  # the statement as written (options too), and the file relative to the output
                kept[key] = display_text(lines[key].text)
                r = self.resolver.resolve(v.path)
                if r.found and not self.usdz:  # (a package does not hold these files)
                    kept[key + "_file"] = os.path.relpath(r.path, self.out_dir).replace(os.sep, "/")
        unknown = [display_text(ln.text and f"{ln.keyword} {ln.text}" or ln.keyword) for ln in mat.unknown_statements()]
        if unknown:
            kept["unknown"] = unknown
        m.customData = {"mtlstudio": _usd_values(kept)}
        self.report.kept[display_text(mat.name)] = sorted(k for k in kept if k != "mtl_name"
                                                          and not k.endswith("_file"))
        return m

    def _asset(self, path: str) -> str:
        """The asset path to write for a texture file: relative to the output's folder.  For a usdz
        package the file is staged as ``textures/<name>`` beside the layer (so the package holds it
        under that name and USD has nothing to relocate), and formats the usdz spec does not allow
        (TGA, BMP, TIFF, DDS...) are converted to PNG on the way."""
        hit = self.assets.get(path)
        if hit is None:
            staged = path
            if self.usdz and not _inside(path, self.out_dir):
                folder = os.path.join(self.out_dir, "textures")
                os.makedirs(folder, exist_ok=True)
                from mtlstudio.fileio import next_free

                ext = os.path.splitext(path)[1].lower()
                convert = ext not in USDZ_IMAGE_FORMATS
                ext = ".png" if convert else ext
                name = next_free(_ident_file(_stem(path)), self.staged_stems)
                self.staged_stems.add(name.lower())
                staged = os.path.join(folder, name + ext)
                if convert:
                    _convert_to_png(path, staged)
                    self.report.warnings.append(f"texture '{os.path.basename(path)}' converted to PNG for the usdz "
                                                "package")
                else:
                    shutil.copyfile(path, staged)
            hit = self.assets[path] = os.path.relpath(staged, self.out_dir).replace(os.sep, "/")
        return hit

    def texture(self, key, tmap, colorspace, channel, *, scale=None, bias=None, factor_key=None, kept=None,
                file_path=None):
        """A UsdUVTexture for ``tmap`` (or an already baked ``file_path``); its output path, or None."""
        Gf, Sdf, T = self.Gf, self.Sdf, self.T
        if tmap is None:
            return None
        if file_path is None:
            r = self.resolver.resolve(tmap.path)
            if not r.found:
                self.report.warnings.append(f"material '{display_text(self.mat.name)}': {key} "
                                            f"'{display_text(tmap.path)}': {r.status}; not connected "
                                            "(kept in customData)")
                kept[f"{key}_missing"] = display_text(tmap.path)
                return None
            file_path = r.path
        if factor_key is not None and (scale is None or max(scale) == 0.0):
            if scale is not None:
                self.report.warnings.append(f"material '{display_text(self.mat.name)}': {factor_key} is 0 0 0 "
                                            f"next to {key}: texture scale 1")
            scale = (1.0, 1.0, 1.0)
        name = {"map_Kd": "diffuseTexture", "map_Ks": "specularTexture", "map_Ke": "emissiveTexture",
                "map_d": "opacityTexture", "map_Pm": "metallicTexture", "map_Pr": "roughnessTexture",
                "map_Ns": "roughnessTexture", "norm": "normalTexture", "bump": "normalTexture",
                "disp": "displacementTexture"}[key]
        tex = self.prim(self.m, name, "Shader")
        self.attr(tex, "info:id", T.Token, "UsdUVTexture", uniform=True)
        self.attr(tex, "inputs:file", T.Asset, Sdf.AssetPath(self._asset(file_path)))
        self.attr(tex, "inputs:sourceColorSpace", T.Token, colorspace)
        wrap = "clamp" if tmap.option("clamp") else "repeat"
        self.attr(tex, "inputs:wrapS", T.Token, wrap)
        self.attr(tex, "inputs:wrapT", T.Token, wrap)
        if scale is not None and tuple(scale) != (1.0, 1.0, 1.0):
            self.attr(tex, "inputs:scale", T.Float4, Gf.Vec4f(*scale, 1.0))
        if bias is not None and tuple(bias) != (0.0, 0.0, 0.0):
            self.attr(tex, "inputs:bias", T.Float4, Gf.Vec4f(*bias, 0.0))
        st_in = self.attr(tex, "inputs:st", T.Float2)
        s, o = [_f32(x) for x in tmap.option("s")], [_f32(x) for x in tmap.option("o")]
        if (s[0], s[1]) != (1.0, 1.0) or (o[0], o[1]) != (0.0, 0.0):
            xf = self.prim(self.m, name + "Transform", "Shader")
            self.attr(xf, "info:id", T.Token, "UsdTransform2d", uniform=True)
            self.connect(self.attr(xf, "inputs:in", T.Float2), self.st_out.path)
            if (s[0], s[1]) != (1.0, 1.0):
                self.attr(xf, "inputs:scale", T.Float2, Gf.Vec2f(s[0], s[1]))
            if (o[0], o[1]) != (0.0, 0.0):
                self.attr(xf, "inputs:translation", T.Float2, Gf.Vec2f(o[0], o[1]))
            self.connect(st_in, self.attr(xf, "outputs:result", T.Float2).path)
        else:
            self.connect(st_in, self.st_out.path)
        if channel == "auto":
            channel = "a" if _channels(file_path) in (2, 4) else "r"
        if channel == "rgb":
            return self.attr(tex, "outputs:rgb", T.Float3).path
        return self.attr(tex, f"outputs:{channel}", T.Float).path

    def baked_roughness(self, tmap, ns, ks, kept):
        """map_Ns baked into a roughness texture (PNG next to the output) through the roughness formula."""
        if tmap is None:
            return None
        r = self.resolver.resolve(tmap.path)
        if not r.found:
            return self.texture("map_Ns", tmap, "raw", "r", kept=kept)  # reports the missing file
        from mtlstudio.render.textures import read_image

        img = read_image(r.path)
        px = img.pixels.astype(np.float64) / (1.0 if img.is_float or img.pixels.dtype != np.uint8 else 255.0)
        chan = {"r": 0, "g": 1, "b": 2, "m": 3}.get(tmap.options.get("imfchan"), 0)
        ns_px = px[..., chan] * (ns if ns is not None else 1000.0)
        ks = ks or (1.0, 1.0, 1.0)
        rough = _rough_array(ns_px, self.roughness, ks)
        out = os.path.join(self.out_dir, f"{_stem(self.out_name)}_{_ident_file(self.mat.name)}_roughness.png")
        _write_gray(out, rough[::-1])
        return self.texture("map_Ns", tmap, "raw", "r", kept=kept, file_path=out)

    def normal_map(self, norm, bump, kept):
        from pxr import Gf, Sdf

        tmap, key = (norm, "norm") if norm is not None else (bump, "bump")
        if tmap is None:
            return None
        bm = max(-FLT_MAX / 2, min(FLT_MAX / 2, float(tmap.option("bm"))))  # 2 * bm stays finite too
        r = self.resolver.resolve(tmap.path)
        path = None
        if r.found and key == "bump" and _channels(r.path) == 1:
            path = self.bake_normal(r.path, bm)
            bm = 1.0
        out = self.texture(key, tmap, "raw", "rgb", scale=(2.0 * bm, 2.0 * bm, 2.0), bias=(-bm, -bm, -1.0),
                           kept=kept, file_path=path)
        if out is not None:
            tex = self.layer.GetPrimAtPath(out.GetPrimPath())
            tex.attributes["inputs:scale"].default = Gf.Vec4f(2.0 * bm, 2.0 * bm, 2.0, 1.0)
            if "inputs:bias" not in tex.attributes:
                self.attr(tex, "inputs:bias", Sdf.ValueTypeNames.Float4, Gf.Vec4f(-bm, -bm, -1.0, 0.0))
            else:
                tex.attributes["inputs:bias"].default = Gf.Vec4f(-bm, -bm, -1.0, 0.0)
        return out

    def bake_normal(self, height_path: str, bm: float) -> str:
        """A one-channel height map as a tangent-space normal map (PNG next to the output)."""
        from mtlstudio.render.textures import read_image

        img = read_image(height_path)
        h = img.pixels[..., 0].astype(np.float64) / (255.0 if img.pixels.dtype == np.uint8 else 1.0)
        h = h[::-1] * bm * 4.0  # back to file row order; 4: a unit height over the whole map is a gentle slope
        gy, gx = np.gradient(h)
        n = np.stack([-gx, gy, np.ones_like(h)], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        out = os.path.join(self.out_dir, f"{_stem(self.out_name)}_{_ident_file(self.mat.name)}_normal.png")
        _write_rgb(out, n * 0.5 + 0.5)
        return out


def _rough_array(ns, mode, ks):
    ns = np.maximum(ns, 0.0)
    if mode == "blender":
        return np.clip(1.0 - np.sqrt(np.minimum(ns, 1000.0) / 1000.0), 0.0, 1.0)
    if mode == "adobe":
        lum = 0.2126 * ks[0] + 0.7152 * ks[1] + 0.0722 * ks[2]
        return np.sqrt(2.0 / (ns * lum + 2.0))
    return (2.0 / (ns + 2.0)) ** 0.25


def _write_gray(path, values):
    _write_png(path, np.clip(np.rint(values * 255.0), 0, 255).astype(np.uint8)[..., None])


def _write_rgb(path, values):
    _write_png(path, np.clip(np.rint(values * 255.0), 0, 255).astype(np.uint8))


def _write_png(path, px):
    import OpenImageIO as oiio

    h, w, c = px.shape
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(os.path.abspath(path)))
    os.close(fd)
    out = oiio.ImageOutput.create(tmp)
    out.open(tmp, oiio.ImageSpec(w, h, c, oiio.UINT8))
    out.write_image(np.ascontiguousarray(px))
    out.close()
    os.replace(tmp, path)


def _inside(path: str, folder: str) -> bool:
    folder = os.path.abspath(folder)
    return os.path.abspath(path).startswith(folder.rstrip(os.sep) + os.sep)


def _convert_to_png(src: str, dst: str) -> None:
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(src)
    if buf.has_error:
        raise OSError(f"{src}: cannot read the texture: {buf.geterror()}")
    spec = buf.spec()
    if spec.format not in (oiio.UINT8, oiio.UINT16):
        buf = oiio.ImageBufAlgo.copy(buf, oiio.UINT16)  # float data: 16-bit PNG keeps most of it
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(os.path.abspath(dst)))
    os.close(fd)
    if not buf.write(tmp):
        os.unlink(tmp)
        raise OSError(f"{dst}: cannot write: {buf.geterror()}")
    os.replace(tmp, dst)


def _channels(path: str) -> int:
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        return 3
    try:
        return int(inp.spec().nchannels)
    finally:
        inp.close()


def _stem(name: str) -> str:
    return os.path.splitext(os.path.basename(name))[0]


def _ident_file(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", display_text(name)) or "material"


#: the largest float32: USD's colours and floats are 32-bit, so an MTL value beyond it (Kd 1e300)
#: is written as this rather than as inf
FLT_MAX = 3.4028234663852886e38


def _f32(x: float) -> float:
    return max(-FLT_MAX, min(FLT_MAX, float(x)))


def _numbers(v):
    """The numbers of a statement's value (a colour, a number, a texture's options)."""
    if hasattr(v, "rgb"):
        return tuple(v.rgb)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (v,)
    if hasattr(v, "options"):
        return tuple(x for o in v.options.values() if isinstance(o, tuple)
                     for x in o if isinstance(x, (int, float)) and not isinstance(x, bool))
    return ()


def _rgb(v):
    return None if v is None else tuple(_f32(c) for c in v.rgb)


def _usd_values(d: dict) -> dict:
    """Python values as scene-description values (colours as Vec3f, lists of text as string arrays)."""
    from pxr import Gf, Vt

    out = {}
    for k, v in d.items():
        if isinstance(v, list) and v and all(isinstance(x, str) for x in v):
            out[k] = Vt.StringArray(v)
        elif isinstance(v, list) and len(v) == 3:
            out[k] = Gf.Vec3f(*(_f32(x) if isinstance(x, (int, float)) else x for x in v))
        else:
            out[k] = v
    return out


def _plain(v):
    if hasattr(v, "rgb"):
        return [float(c) for c in v.rgb]
    if hasattr(v, "path"):
        return v.path
    return v if isinstance(v, (bool, int, float, str)) else str(v)


def _begin(out_path: str, report: Report, resolver, roughness: str, usdz: bool = False):
    """A new layer with the root Xform and its Materials scope, and the author for materials."""
    from pxr import Sdf

    layer = Sdf.Layer.CreateAnonymous(os.path.splitext(out_path)[1])
    asset = _identifier(_stem(out_path), set()) or "Asset"
    author = _Author(layer, os.path.dirname(os.path.abspath(out_path)), resolver, report, roughness, {})
    author.out_name = out_path
    author.usdz = usdz
    layer.pseudoRoot.SetInfo("upAxis", "Y")
    layer.pseudoRoot.SetInfo("metersPerUnit", 1.0)
    root = Sdf.PrimSpec(layer, asset, Sdf.SpecifierDef, "Xform")
    root.SetInfo("kind", "component")
    layer.defaultPrim = asset
    scope = Sdf.PrimSpec(root, "Materials", Sdf.SpecifierDef, "Scope")
    return layer, root, scope, author


def _write_materials(materials, scope, author, report, resolvers=None) -> dict:
    """Author every material; returns MTL name (first definition wins) -> material prim path.
    ``resolvers``: one per material (its library's folder), else the author's own for all."""
    from pxr import Sdf

    used: set = set()
    paths: dict = {}
    first: dict = {}
    with Sdf.ChangeBlock():
        for k, mat in enumerate(materials):
            if resolvers is not None:
                author.resolver = resolvers[k]
            if mat.name in first:
                report.warnings.append(f"material '{mat.display_name}' (line {mat.line}) repeats the name of line "
                                       f"{first[mat.name]}; written as a separate material")
            first.setdefault(mat.name, mat.line)
            prim = author.material(scope, _identifier(mat.name, used), mat)
            paths.setdefault(mat.name, prim.path)
            report.materials += 1
    return paths


def _save(layer, out_path: str) -> None:
    out_dir = os.path.dirname(os.path.abspath(out_path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(out_path) + ".", suffix=os.path.splitext(out_path)[1],
                               dir=out_dir)
    os.close(fd)
    try:
        if not layer.Export(tmp):
            raise OSError(f"{out_path}: USD could not write the layer")
        os.replace(tmp, out_path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def convert_document(doc, src_path: str, out_path: str, *, roughness: str = "beckmann", resolver=None,
                     usdz: bool = False) -> Report:
    """Write the MTL document's materials to a USD file (usda or usdc by extension), atomically.
    ``usdz``: the file will be packaged; textures in other formats than PNG / JPEG / EXR become PNG."""
    from mtlstudio.mtl.resolver import FileResolver

    report = Report()
    resolver = resolver or FileResolver(os.path.dirname(os.path.abspath(src_path)))
    layer, _, scope, author = _begin(out_path, report, resolver, roughness, usdz)
    _write_materials(doc.materials, scope, author, report)
    _save(layer, out_path)
    return report


def convert_obj(obj_path: str, out_path: str, *, roughness: str = "beckmann", allow_outside: bool = False,
                usdz: bool = False) -> Report:
    """An OBJ asset: a Mesh per object / group (its polygons and shared points as in the file, normals
    and st face-varying), GeomSubsets per material with MaterialBindingAPI, and the materials of
    its mtllibs.  Raises ``ObjError``."""
    from pxr import Sdf, Vt

    from mtlstudio.geometry.obj import parse_obj, smooth_normals
    from mtlstudio.mtl.library import read_mtllibs
    from mtlstudio.mtl.resolver import FileResolver

    with open(obj_path, "rb") as f:
        model = parse_obj(f.read())
    smooth_normals(model)
    report = Report()
    folder = os.path.dirname(os.path.abspath(obj_path))
    docs, report.warnings = read_mtllibs(obj_path, model.mtllibs, allow_outside=allow_outside)
    materials = [m for doc, _ in docs for m in doc.materials]
    # texture names are relative to their library's folder (usually the OBJ's)
    by_folder = {os.path.dirname(lib): FileResolver(os.path.dirname(lib), allow_outside=allow_outside)
                 for _, lib in docs}
    resolvers = [by_folder[os.path.dirname(lib)] for doc, lib in docs for _ in doc.materials]
    layer, root, scope, author = _begin(out_path, report, FileResolver(folder, allow_outside=allow_outside),
                                        roughness, usdz)
    paths = _write_materials(materials, scope, author, report, resolvers)
    T = Sdf.ValueTypeNames

    def attr(prim, name, type_name, value, *, uniform=False, interpolation=None):
        a = Sdf.AttributeSpec(prim, name, type_name, Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying)
        a.default = value
        if interpolation:
            a.SetInfo("interpolation", interpolation)
        return a

    def bind(prim, material_path):
        prim.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=["MaterialBindingAPI"]))
        rel = Sdf.RelationshipSpec(prim, "material:binding", custom=False)
        rel.targetPathList.explicitItems.append(material_path)

    # one mesh per object / group, its faces in file order per material; authored through Sdf in one
    # change block (the Usd API would notify the stage at every attribute)
    # every triangle of every part, in part order, then sorted (stably) by object / group: a mesh's
    # triangles are its parts' in part order, each part's in file order
    parts = model.parts
    tri_group = np.concatenate([p.triangle_group for p in parts]) if parts else np.zeros(0, np.int64)
    tri_part = np.concatenate([np.full(len(p.triangle_group), k) for k, p in enumerate(parts)]) if parts else \
        np.zeros(0, np.int64)
    all_pidx = np.concatenate([p.position_index for p in parts]) if parts else np.zeros(0, np.int64)
    all_start = np.concatenate([p.face_start for p in parts]) if parts else np.zeros(0, bool)
    all_nrm = np.vstack([p.normals for p in parts]) if parts else np.zeros((0, 3))
    uv_parts = [p.uvs is not None for p in parts]
    all_uv = np.vstack([p.uvs if p.uvs is not None else np.zeros((len(p.positions), 2)) for p in parts]) \
        if parts else np.zeros((0, 2))
    order = np.argsort(tri_group, kind="stable")
    groups, starts = np.unique(tri_group[order], return_index=True)
    stops = np.r_[starts[1:], len(order)]
    # the OBJ's polygons again, for every mesh at once: a face's fan (0 1 2) (0 2 3) ... gives its
    # first triangle's three corners, then the last corner of each further triangle (a face's
    # triangles are together in file order, and stay so in the stable sort)
    start = all_start[order]
    keep = np.ones((len(order), 3), bool)
    keep[~start, :2] = False
    corners = (order[:, None] * 3 + np.arange(3))[keep]
    corner_at = np.r_[0, np.cumsum(np.where(start, 3, 1))]  # first corner of each sorted triangle
    face_at = np.r_[0, np.cumsum(start)]  # first face of each sorted triangle
    counts_all = (np.bincount(np.cumsum(start) - 1, minlength=int(start.sum())) + 2).astype(np.int32)
    face_part = tri_part[order][start]  # the part (material) of each face
    # shared points per mesh, as in the file: the vertices its faces use, each once, in file order
    nv = max(len(model.vertices), 1)
    mesh_of_corner = np.repeat(np.arange(len(groups)), np.diff(corner_at[np.r_[starts, len(order)]]))
    keys, fvi_all = np.unique(mesh_of_corner * nv + all_pidx[corners], return_inverse=True)
    point_at = np.searchsorted(keys, np.arange(len(groups) + 1) * nv)  # first point of each mesh
    fvi_all = (fvi_all - point_at[mesh_of_corner]).astype(np.int32)
    P_all = model.vertices[keys % nv]
    N_all, UV_all = all_nrm[corners], all_uv[corners]
    if max(np.abs(P_all).max(initial=0), np.abs(UV_all).max(initial=0), np.abs(N_all).max(initial=0)) > FLT_MAX:
        big = np.abs(P_all).max(axis=1) > FLT_MAX
        for g in range(len(groups)):  # which meshes, for the report
            if big[point_at[g]:point_at[g + 1]].any() or max(
                    np.abs(a[corner_at[starts[g]]:corner_at[stops[g]]]).max(initial=0) for a in (UV_all, N_all)) > FLT_MAX:
                name = model.objects[groups[g]] if groups[g] >= 0 else "mesh"
                report.warnings.append(f"{display_text(name)}: coordinates beyond float32 are written as +-{FLT_MAX:.7g}")
        P_all, N_all, UV_all = (np.clip(a, -FLT_MAX, FLT_MAX) for a in (P_all, N_all, UV_all))
    P32, N32, UV32 = (np.ascontiguousarray(a, np.float32) for a in (P_all, N_all, UV_all))
    used: set = set()
    with Sdf.ChangeBlock():
        geom = Sdf.PrimSpec(root, "Geom", Sdf.SpecifierDef, "Scope")
        for k, (g, a, b) in enumerate(zip(groups.tolist(), starts.tolist(), stops.tolist())):
            name = _identifier(model.objects[g] if g >= 0 else "mesh", used)
            c0, c1 = int(corner_at[a]), int(corner_at[b])
            f0, f1 = int(face_at[a]), int(face_at[b])
            p0, p1 = int(point_at[k]), int(point_at[k + 1])
            counts, fvi, M = counts_all[f0:f1], fvi_all[c0:c1], face_part[f0:f1]
            has_uv = any(uv_parts[j] for j in np.unique(M).tolist())
            P = P32[p0:p1]
            mesh = Sdf.PrimSpec(geom, name, Sdf.SpecifierDef, "Mesh")
            attr(mesh, "subdivisionScheme", T.Token, "none", uniform=True)
            attr(mesh, "points", T.Point3fArray, Vt.Vec3fArray.FromNumpy(P))
            attr(mesh, "faceVertexCounts", T.IntArray, Vt.IntArray.FromNumpy(counts))
            attr(mesh, "faceVertexIndices", T.IntArray, Vt.IntArray.FromNumpy(fvi))
            attr(mesh, "extent", T.Float3Array, Vt.Vec3fArray.FromNumpy(np.stack([P.min(axis=0), P.max(axis=0)])))
            attr(mesh, "normals", T.Normal3fArray, Vt.Vec3fArray.FromNumpy(N32[c0:c1]), interpolation="faceVarying")
            if has_uv:
                attr(mesh, "primvars:st", T.TexCoord2fArray, Vt.Vec2fArray.FromNumpy(UV32[c0:c1]),
                     interpolation="faceVarying")
            kinds = list(dict.fromkeys(M.tolist()))

            def material_of(k):
                mname = model.parts[k].material
                if mname in paths:
                    return paths[mname]
                if mname is not None:
                    report.warnings.append(f"usemtl '{display_text(mname)}' is not in any mtllib: faces left unbound")
                return None

            if len(kinds) == 1:
                m = material_of(kinds[0])
                if m is not None:
                    bind(mesh, m)
                continue
            attr(mesh, "subsetFamily:materialBind:familyType", T.Token, "nonOverlapping", uniform=True)
            mesh.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=["MaterialBindingAPI"]))
            sub_names: set = set()
            for k in kinds:
                sub = Sdf.PrimSpec(mesh, _identifier(model.parts[k].material or "unbound", sub_names),
                                   Sdf.SpecifierDef, "GeomSubset")
                attr(sub, "elementType", T.Token, "face", uniform=True)
                attr(sub, "familyName", T.Token, "materialBind", uniform=True)
                attr(sub, "indices", T.IntArray, Vt.IntArray.FromNumpy(np.flatnonzero(M == k).astype(np.int32)))
                m = material_of(k)
                if m is not None:
                    bind(sub, m)
    _save(layer, out_path)
    return report


def validate(path: str) -> list[str]:
    """usd-core's validators on a USD file: the error messages (none when it is valid)."""
    from pxr import Usd, UsdValidation

    stage = Usd.Stage.Open(path)
    ctx = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
    out = []
    for e in ctx.Validate(stage):
        if e.GetType() == UsdValidation.ValidationErrorType.Error:
            out.append(e.GetMessage())
    return out


def package_usdz(usd_path: str, usdz_path: str) -> None:
    """A usdz package of ``usd_path`` and the textures it references (written atomically).

    The exporter stages every texture beside the layer (``textures/``), so the package is the layer
    first and each file under the name the layer already uses (``Sdf.ZipFileWriter`` aligns them as
    the usdz spec asks); ``UsdUtils.CreateNewUsdzPackage`` would move them into numbered folders
    and warn about references it cannot resolve after doing so.  A layer that references files
    elsewhere goes through ``CreateNewUsdzPackage``."""
    from pxr import Sdf, UsdUtils

    folder = os.path.dirname(os.path.abspath(usd_path))
    _, assets, unresolved = UsdUtils.ComputeAllDependencies(usd_path)
    rel = [os.path.relpath(a, folder) for a in assets]
    fd, tmp = tempfile.mkstemp(suffix=".usdz", dir=os.path.dirname(os.path.abspath(usdz_path)))
    os.close(fd)
    try:
        if unresolved or any(r.startswith("..") or os.path.isabs(r) for r in rel):
            if not UsdUtils.CreateNewUsdzPackage(usd_path, tmp):
                raise OSError(f"{usdz_path}: the usdz package could not be written")
        else:
            writer = Sdf.ZipFileWriter.CreateNew(tmp)
            writer.AddFile(usd_path, os.path.basename(usd_path))
            for a, r in zip(assets, rel):
                writer.AddFile(a, r.replace(os.sep, "/"))
            if not writer.Save():
                raise OSError(f"{usdz_path}: the usdz package could not be written")
        os.replace(tmp, usdz_path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


__all__ = ["USD_MAPPING", "Report", "convert_document", "package_usdz", "roughness_from_ns", "ns_from_roughness",
           "validate"]
