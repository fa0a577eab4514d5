"""USD -> MTL: UsdPreviewSurface materials back to an MTL library, through the inverse of the
mapping in ``usd_export.py`` (roughness -> Ns by the same --roughness formula, texture networks
-> maps with -s / -o / -clamp / -bm / -mm), and what the export kept in ``customData``."""

from __future__ import annotations

import functools
import os

from mtlstudio.usd.export import ns_from_roughness

ORDER = ("Ka", "Kd", "Ks", "Ke", "Tf", "Ns", "Ni", "d", "illum", "sharpness", "Pr", "Pm", "Ps", "Pc", "Pcr",
         "aniso", "anisor", "map_aat")


def _texture(shader_input):
    """(UsdUVTexture shader, output name) connected to an input, or (None, None)."""
    from pxr import UsdShade

    if not shader_input or not shader_input.HasConnectedSource():
        return None, None
    src = shader_input.GetConnectedSources()[0]
    if not src:
        return None, None
    s = UsdShade.Shader(src[0].source.GetPrim())
    return (s, src[0].sourceName) if s.GetIdAttr().Get() == "UsdUVTexture" else (None, None)


def _get(shader, name):
    i = shader.GetInput(name)
    return i.Get() if i and i.Get() is not None else None


def _map_text(tex, out_dir, usd_dir, *, extra=()):
    """The value text of a map statement for a UsdUVTexture: options, then the file."""
    from pxr import UsdShade

    opts = list(extra)
    st = tex.GetInput("st")
    if st and st.HasConnectedSource():
        xf = UsdShade.Shader(st.GetConnectedSources()[0][0].source.GetPrim())
        if xf.GetIdAttr().Get() == "UsdTransform2d":
            s, t = _get(xf, "scale"), _get(xf, "translation")
            if s is not None and tuple(s) != (1.0, 1.0):
                opts.append(f"-s {_n(s[0])} {_n(s[1])}")
            if t is not None and tuple(t) != (0.0, 0.0):
                opts.append(f"-o {_n(t[0])} {_n(t[1])}")
    if _get(tex, "wrapS") == "clamp":
        opts.append("-clamp on")
    asset = _get(tex, "file")
    path = asset.resolvedPath or os.path.join(usd_dir, asset.path) if asset is not None else ""
    path = _unpacked(path, out_dir)
    rel = os.path.relpath(path, out_dir) if os.path.isabs(path) else asset.path
    return " ".join(opts + [rel.replace(os.sep, "/")])


@functools.lru_cache(maxsize=4)
def _open_package(package: str, stamp: tuple):
    """A usdz package opened once for all the textures taken out of it (``stamp``: its size and
    modification time, so a package written again is opened again)."""
    from pxr import Sdf

    return Sdf.ZipFile.Open(package)


def _unpacked(path: str, out_dir: str) -> str:
    """A texture inside a usdz package (``/x/scene.usdz[textures/a.png]``) copied out to
    ``out_dir/scene_textures/textures/a.png`` (an MTL cannot point into a package); other paths as
    they are."""
    if not (path.endswith("]") and ".usdz[" in path):
        return path
    from mtlstudio.fileio import write_atomic

    package, inner = path[:-1].split("[", 1)
    if ".." in inner.split("/"):
        return path
    target = os.path.join(out_dir, os.path.splitext(os.path.basename(package))[0] + "_textures",
                          *inner.split("/"))
    if not os.path.exists(target):
        st = os.stat(package)
        zf = _open_package(package, (st.st_size, st.st_mtime_ns))
        data = zf.GetFile(inner) if zf else None
        if data is None:
            return path
        os.makedirs(os.path.dirname(target), exist_ok=True)
        write_atomic(target, bytes(data))
    return target


def _rebased(key: str, text: str, file: str | None, usd_dir: str, out_dir: str) -> str:
    """A map statement kept as written, its file name made relative to the new MTL's folder when the
    export recorded where the file is (relative to the USD file)."""
    from mtlstudio.mtl.document import parse

    if not file:
        return text
    tmap = parse(f"newmtl m\n{key} {text}\n".encode("utf-8", "surrogateescape")).materials[0].get(key)
    if tmap is None or not text.endswith(tmap.path):
        return text
    new = os.path.relpath(os.path.join(usd_dir, file), out_dir).replace(os.sep, "/")
    return text[: len(text) - len(tmap.path)] + new


def _round(v):
    """USD stores float32: write the 7 significant digits it holds, not its binary noise."""
    if isinstance(v, tuple):
        return tuple(_round(x) for x in v)
    if isinstance(v, float):
        return float(f"{v:.7g}")
    return v


def _n(x):
    from mtlstudio.mtl.values import format_number

    return format_number(round(float(x), 7))


def usd_to_mtl(usd_path: str, out_path: str, *, roughness: str = "beckmann") -> list[str]:
    """Write the USD file's UsdPreviewSurface materials as an MTL library; returns warnings."""
    from pxr import Usd, UsdShade

    from mtlstudio.mtl.document import parse
    from mtlstudio.fileio import write_atomic

    stage = Usd.Stage.Open(usd_path)
    usd_dir = os.path.dirname(os.path.abspath(usd_path))
    out_dir = os.path.dirname(os.path.abspath(out_path))
    doc = parse(b"# converted from " + os.path.basename(usd_path).encode("utf-8", "surrogateescape") +
                b" by mtlstudio\n")
    warnings = []
    for prim in stage.Traverse():
        if not prim.IsA(UsdShade.Material):
            continue
        mat = UsdShade.Material(prim)
        surface = mat.ComputeSurfaceSource()[0]
        kept = dict(prim.GetCustomData().get("mtlstudio", {}))
        name = kept.pop("mtl_name", None) or prim.GetDisplayName() or prim.GetName()
        m = doc.add_material(name)
        values = {}
        maps = {}
        if not surface or surface.GetIdAttr().Get() != "UsdPreviewSurface":
            warnings.append(f"{prim.GetPath()}: no UsdPreviewSurface; written without values")
        else:
            sh = surface
            for inp, key, mkey in (("diffuseColor", "Kd", "map_Kd"), ("specularColor", "Ks", "map_Ks"),
                                   ("emissiveColor", "Ke", "map_Ke")):
                tex, _ = _texture(sh.GetInput(inp))
                if tex is not None:
                    scale = _get(tex, "scale")
                    values[key] = tuple(scale)[:3] if scale is not None else (1.0, 1.0, 1.0)
                    maps[mkey] = _map_text(tex, out_dir, usd_dir)
                elif _get(sh, inp) is not None:
                    values[key] = tuple(_get(sh, inp))
            spec_wf = _get(sh, "useSpecularWorkflow")
            for inp, key, mkey in (("metallic", "Pm", "map_Pm"), ("opacity", "d", "map_d"), ("ior", "Ni", None),
                                   ("clearcoat", "Pc", None), ("clearcoatRoughness", "Pcr", None)):
                tex, out = _texture(sh.GetInput(inp))
                if tex is not None and mkey:
                    chan = {"a": ["-imfchan m"], "r": ["-imfchan r"]}.get(out, []) if mkey == "map_d" else []
                    maps[mkey] = _map_text(tex, out_dir, usd_dir, extra=chan)
                    scale = _get(tex, "scale")
                    if key == "d":  # the export scales the opacity texture by d
                        values["d"] = float(scale[0]) if scale is not None else 1.0
                elif _get(sh, inp) is not None and not (key == "Pm" and spec_wf == 1):
                    values[key] = float(_get(sh, inp))
            rough = sh.GetInput("roughness")
            tex, _ = _texture(rough)
            metallic_wf = spec_wf == 0
            if tex is not None:
                maps["map_Pr" if metallic_wf else "map_Ns"] = _map_text(tex, out_dir, usd_dir)
            elif _get(sh, "roughness") is not None:
                r = float(_get(sh, "roughness"))
                if metallic_wf:
                    values["Pr"] = r
                else:
                    values["Ns"] = ns_from_roughness(r, roughness, values.get("Ks", (1.0, 1.0, 1.0)))
            tex, _ = _texture(sh.GetInput("normal"))
            if tex is not None:
                scale = _get(tex, "scale")
                bm = float(scale[0]) / 2.0 if scale is not None else 1.0
                maps["norm"] = _map_text(tex, out_dir, usd_dir, extra=[f"-bm {_n(bm)}"] if bm != 1.0 else [])
            tex, _ = _texture(sh.GetInput("displacement"))
            if tex is not None:
                scale, bias = _get(tex, "scale"), _get(tex, "bias")
                gain = float(scale[0]) if scale is not None else 1.0
                base = float(bias[0]) if bias is not None else 0.0
                mm = [f"-mm {_n(base)} {_n(gain)}"] if (base, gain) != (0.0, 1.0) else []
                maps["disp"] = _map_text(tex, out_dir, usd_dir, extra=mm)
        spelled = {}  # colours kept as written (spectral / xyz)
        for key in ("Ka", "Tf", "sharpness", "illum", "Ps", "aniso", "anisor", "map_aat"):
            if key in kept:
                v = kept[key]
                if isinstance(v, str) and key in ("Ka", "Tf"):
                    spelled[key] = v
                else:
                    values[key] = tuple(v) if hasattr(v, "__len__") and not isinstance(v, str) else v
        for key in ("map_Ka", "decal", "refl", "map_Ps"):
            if key in kept:
                maps[key] = _rebased(key, kept[key], kept.get(key + "_file"), usd_dir, out_dir)
        for key, v in kept.items():
            if key.endswith("_missing"):
                maps.setdefault(key[: -len("_missing")], v)
        for key in ORDER:
            if key in values:
                m.set(key, _round(values[key]))
            elif key in spelled:
                m.set_text(key, spelled[key])
        for key, text in maps.items():
            m.set_text(key, text)
        for line in kept.get("unknown", ()):
            m.append_verbatim(line)
    write_atomic(out_path, doc.write())
    return warnings

