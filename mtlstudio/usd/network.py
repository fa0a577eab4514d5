"""One MTL material as a UsdPreviewSurface network in a drafted layer (``draft.py``), by the
statement table's USD column.

Per material: a ``Material`` prim, one ``UsdPreviewSurface`` wired to ``outputs:surface`` and one
``UsdPrimvarReader_float2`` reading ``st``; each input of ``mapping.EXPORT_INPUTS`` (walked through
``export_plan``) gets the statements the table maps to it: a value (``colour``, ``float``), a
``UsdUVTexture`` (``texture``, scaled by its ``factor`` statement), or a formula (``ns``, ``opacity``, ``displacement``,
``normal``).  Everything else is kept in the prim's ``customData`` (``mtlstudio`` dictionary).
"""

from __future__ import annotations

import os

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import display_text
from mtlstudio.mtl.resolver import OUTSIDE
from mtlstudio.mtl.semantics import convention as convention_of
from mtlstudio.mtl.semantics import effective_opacity, map_factor
from mtlstudio.usd.draft import T
from mtlstudio.usd.network_textures import NetworkTextures
from mtlstudio.usd.mapping import (FLT_MAX, FORMULA_RULES, export_plan, f32, float32, keep_bytes, metallic_workflow,
                                   ns_from_roughness, number_word, numbers, option_words, plain, rgb, round7,
                                   roughness_from_ns, specular_from_ks, stem, usd_values, workflow_rows)


class Author:
    """Writes material networks into one drafted layer (``report`` collects warnings and what was
    kept): what the layer's networks share (the draft, the resolver, the textures staged for it, the
    convention found per document); each material's own state is its ``Network``'s."""

    def __init__(self, draft, out_path: str, resolver, report, roughness: str | None, *, usdz: bool = False,
                 textures: str = "reference", force: bool = True, convention: str = "auto",
                 specular: str = "fitted"):
        from pxr import Gf

        self.Gf, self.T = Gf, T
        self.draft, self.resolver, self.report = draft, resolver, report
        self.out_name, self.out_dir = out_path, os.path.dirname(os.path.abspath(out_path))
        self.usdz, self.force = usdz, force
        # the Ns -> roughness formula asked for (None: beckmann, or blender's for a Blender file)
        self.asked_roughness = roughness
        self.specular = specular  # the Ks -> specularColor formula (mapping.SPECULAR_MODES)
        self.convention, self.conventions = convention, {}  # id(doc) -> "spec" / "blender"
        # where texture files are copied to, named relative to the layer: a usdz package's
        # textures/, or with --textures copy <stem>_textures/ (the output folder moves on its own)
        self.stage_dir = os.path.join(self.out_dir, "textures") if usdz else \
            os.path.join(self.out_dir, f"{stem(out_path)}_textures") if textures == "copy" else None
        self.assets: dict = {}  # texture file on disk -> asset path written
        self.staged_stems: set = set()  # names (lower case, no extension) taken in a usdz's textures/

    def material(self, parent, ident, mat):
        """Write one material's network under ``parent``; returns its drafted Material prim."""
        return Network(self, mat).write(parent, ident)

    # -- textures ---------------------------------------------------------------------------
    def asset(self, path: str) -> str:
        """The asset path to write for a texture file (``staging.asset_path``)."""
        from mtlstudio.usd.staging import asset_path

        return asset_path(self, path)


class Network(NetworkTextures):
    """One material's network, written once (``write``): what the material says (its lines and
    values, its convention and workflow) and what its network has so far (the prims, what was used,
    connected and kept).  The layer's shared parts (the draft, the resolver, the report, the staged
    textures) are its ``author``'s."""

    def __init__(self, author: Author, mat):
        self.author, self.mat = author, mat
        self.Gf, self.T = author.Gf, author.T
        self.draft, self.resolver, self.report = author.draft, author.resolver, author.report
        self.out_name, self.out_dir, self.usdz, self.force = author.out_name, author.out_dir, author.usdz, author.force
        self.stage_dir = author.stage_dir

    def prim(self, parent, name, type_name):
        return self.draft.prim(parent, name, type_name)

    def attr(self, prim, name, type_name, value=None, *, uniform=False):
        return prim.attr(name, type_name, value, uniform=uniform)

    def connect(self, attr, source):
        """``attr`` takes its value from the attribute ``source`` (a drafted output)."""
        attr.connections.append(source.path)

    def asset(self, path: str) -> str:
        return self.author.asset(path)

    def warn(self, text: str):
        self.report.warnings.append(f"material '{display_text(self.mat.name)}': {text}")

    # -- the network ------------------------------------------------------------------------
    def write(self, parent, ident):
        T, mat = self.T, self.mat
        m = self.prim(parent, ident, "Material")
        if ident != display_text(mat.name):
            m.info["displayName"] = display_text(mat.name)
        shader = self.prim(m, "PreviewSurface", "Shader")
        self.attr(shader, "info:id", T.Token, "UsdPreviewSurface", uniform=True)
        out = self.attr(shader, "outputs:surface", T.Token)
        self.connect(self.attr(m, "outputs:surface", T.Token), out)
        reader = self.prim(m, "stReader", "Shader")
        self.attr(reader, "info:id", T.Token, "UsdPrimvarReader_float2", uniform=True)
        self.attr(reader, "inputs:varname", T.String, "st")
        self.st_out = self.attr(reader, "outputs:result", T.Float2)
        self.m, self.shader, self.mat = m, shader, mat
        self.kept = {"mtl_name": display_text(mat.name)}
        keep_bytes(self.kept, "mtl_name", mat.name)
        # statements written as inputs (the rest is kept in customData), and map -> (asset, baked)
        self.used: set = set()
        self.connected: dict = {}
        # one pass over the material's lines (the last of a repeated statement wins, as for look-ups)
        self.lines = {ln.key: ln for ln in mat.lines if ln.key is not None and ln.value is not None}
        self.values = {key: ln.value for key, ln in self.lines.items()}
        if any(abs(x) > FLT_MAX for v in self.values.values() for x in numbers(v)):
            self.warn(f"values beyond float32 are written as +-{FLT_MAX:.7g}")
        doc = getattr(mat, "doc", None)
        conventions = self.author.conventions
        if id(doc) not in conventions:
            conventions[id(doc)] = convention_of(doc, self.author.convention)
        self.blender = conventions[id(doc)] == "blender"
        self.roughness = self.author.asked_roughness or ("blender" if self.blender else "beckmann")
        # Blender's metallic texture is its refl map
        self.blender_metallic = self.blender and "refl" in self.values and not any(
            k in self.values for k in ("Pm", "map_Pm"))
        self.workflow = "metallic" if metallic_workflow(self.values.get) or self.blender_metallic else "specular"
        # illum 0 and 1 have no highlight: without Ks, UsdPreviewSurface's default (F0 0.04) would add one
        self.no_highlight = self.workflow == "specular" and self.values.get("illum") in (0, 1) and not any(
            r.keyword in self.values for r in workflow_rows("specular"))
        if self.no_highlight:
            self.kept["no_highlight"] = True  # (USD -> MTL writes no Ks for the black specularColor)
        # illum 0 is "colour on, ambient off": Kd shown as it is, unlit; UsdPreviewSurface is always
        # lit, so its colour is written as emissiveColor over a black diffuseColor (Ke, which illum 0
        # does not show, is kept in customData); USD -> MTL gives Kd back (``unlit`` says so)
        self.unlit = self.workflow == "specular" and self.values.get("illum") == 0 and any(
            k in self.values for k in ("Kd", "map_Kd"))
        if self.unlit:
            self.kept["unlit"] = True
        values = self.values
        for inp, value_row, tex_row, specials in export_plan(self.workflow):
            if inp == "metallic":
                self.use_specular_workflow()
                if self.blender_metallic:
                    self.blender_texture("refl", "metallic")
                    continue
            given = (value_row is not None and value_row.keyword in values) or (tex_row is not None and
                                                                                 tex_row.keyword in values)
            if self.unlit and inp in ("diffuseColor", "emissiveColor"):
                if inp == "diffuseColor":
                    self.generic("emissiveColor", value_row, tex_row)
                    self.attr(self.shader, "inputs:diffuseColor", self.T.Color3f, self.Gf.Vec3f(0.0, 0.0, 0.0))
            elif inp == "specularColor" and self.no_highlight:
                self.attr(self.shader, "inputs:specularColor", self.T.Color3f, self.Gf.Vec3f(0.0, 0.0, 0.0))
            elif not (given and self.generic(inp, value_row, tex_row)):
                for rule in specials:
                    if rule in FORMULA_RULES:
                        getattr(self, FORMULA_RULES[rule][0])()
        self.keep_the_rest()
        return m

    def use_specular_workflow(self):
        get = self.values.get
        if self.workflow == "metallic":
            self.attr(self.shader, "inputs:useSpecularWorkflow", self.T.Int, 0)
        elif self.no_highlight or any(get(r.keyword) is not None for r in workflow_rows("specular")):
            self.attr(self.shader, "inputs:useSpecularWorkflow", self.T.Int, 1)

    def generic(self, inp: str, value_row, tex_row) -> bool:
        """A value and / or a texture scaled by it; True when the input was authored."""
        get = self.values.get
        colour = value_row is not None and value_row.usd.rule == "colour"
        value = None if value_row is None else (rgb(get(value_row.keyword)) if colour else get(value_row.keyword))
        tex = None
        if tex_row is not None:
            u = tex_row.usd
            scale = None
            if u.factor and value is not None:  # the texture times its factor statement (a colour or a number)
                scale = value if colour else (f32(value),) * 3
            tex = self.texture(tex_row.keyword, get(tex_row.keyword), u.colorspace, u.channel, scale=scale,
                               factor_key=u.factor or None)
        if tex is None and value is None:
            return False
        self.used.update(r.keyword for r in (value_row, tex_row) if r is not None and r.keyword in self.values)
        a = self.attr(self.shader, f"inputs:{inp}", self.T.Color3f if colour else self.T.Float)
        if tex is not None:
            self.connect(a, tex)
        else:
            a.default = self.Gf.Vec3f(*value) if colour else f32(value)
        return True

    def blender_texture(self, key: str, inp: str) -> bool:
        """Blender's convention: ``map_Ns`` is a roughness texture, ``refl`` a metallic one, each
        read from the channel ``-imfchan`` names (packed glTF-style images), else red."""
        tmap = self.values.get(key)
        if tmap is None:
            return False
        chan = {"g": "g", "b": "b", "m": "a"}.get(tmap.options.get("imfchan"), "r")
        tex = self.texture(key, tmap, "raw", chan, prim=f"{inp}Texture", fallback=None)
        if tex is not None:
            self.connect(self.attr(self.shader, f"inputs:{inp}", self.T.Float), tex)
        return tex is not None

    def specular_color(self):
        """Ks and map_Ks as specularColor, through the formula asked for (``mapping.specular_from_ks``,
        of the roughness the export writes); the values written are kept, so that USD -> MTL gives
        Ks back as it was."""
        get = self.values.get
        ks, tmap = rgb(get("Ks")), get("map_Ks")
        ns = get("Ns")
        rough = float32(roughness_from_ns(ns, self.roughness, ks or (1.0, 1.0, 1.0))) if ns is not None else 0.5
        mode = self.author.specular
        blender = self.blender and mode == "fitted"  # (Blender's Specular, unless --specular literal)
        mode = "blender" if blender else mode
        tex = None
        if tmap is not None:
            strength, replaced = map_factor(ks)  # (what the map is multiplied by)
            written = specular_from_ks(strength, rough, mode, blender)
            tex = self.texture("map_Ks", tmap, "sRGB", "rgb", scale=written)
            if tex is not None and replaced:
                self.warn("Ks is 0 0 0 next to map_Ks: the map at full strength")
                self.kept["Ks_factor"] = "black"
            elif tex is not None and ks is None:
                self.kept["Ks_factor"] = "absent"
        if tex is None and ks is None:
            return
        if tex is None:
            written = specular_from_ks(ks, rough, mode, blender)
        self.used.update(k for k in ("Ks", "map_Ks") if k in self.values and (k == "Ks" or tex is not None))
        a = self.attr(self.shader, "inputs:specularColor", self.T.Color3f)
        if tex is not None:
            self.connect(a, tex)
        else:
            a.default = self.Gf.Vec3f(*(f32(c) for c in written))
        if mode != "literal":
            self.kept.update(specular_mapping=mode, specularColor_value=[float(float32(c)) for c in written])
            if ks is not None:
                self.kept["Ks_value"] = [float(c) for c in ks]

    def roughness_from_ns(self):
        get = self.values.get
        ns, ks = get("Ns"), rgb(get("Ks"))
        if self.blender and self.blender_texture("map_Ns", "roughness"):
            return  # (Ns, which Blender wrote from the same roughness, is kept)
        rough_tex = self.baked_roughness(get("map_Ns"), ns, ks)
        if rough_tex is None and ns is not None:
            self.used.add("Ns")  # (baked into a texture, Ns is kept: it comes back beside its map_Ns)
        if rough_tex is not None or ns is not None:
            a = self.attr(self.shader, "inputs:roughness", self.T.Float)
            if rough_tex is not None:
                self.connect(a, rough_tex)
            else:
                a.default = rough = float32(roughness_from_ns(ns, self.roughness, ks or (1.0, 1.0, 1.0)))
                back = ns_from_roughness(rough, self.roughness, ks or (1.0, 1.0, 1.0))
                # USD -> MTL inverts by its own --roughness: Ns as it was, where that may not give it back
                if round7(back) != round7(float(ns)) or self.roughness != "beckmann":
                    self.kept.update(Ns_value=float(ns), roughness_value=rough)

    def opacity(self):
        get = self.values.get
        if get("d") is None and get("Tr") is None and get("map_d") is None:
            return
        opacity = effective_opacity(self.mat)[0]
        self.used.update(k for k in ("d", "Tr") if k in self.values)
        # USD -> MTL writes d from opacity: Tr, and a d read otherwise than it says (d 0 on an opaque
        # illum), come back as they were while opacity is unchanged
        reread = get("d") is not None and f32(get("d").factor) != f32(opacity)
        if get("Tr") is not None or reread:
            if get("d") is not None:
                self.kept["d_value"] = float(get("d").factor)
            if get("Tr") is not None:
                self.kept["Tr_value"] = float(get("Tr"))
            self.kept["opacity_value"] = f32(opacity)
        dmap = get("map_d")
        chan = None
        if dmap is not None:
            c = dmap.options.get("imfchan")
            chan = "a" if c == "m" else "r" if c in ("l", "r", "g", "b", "z") else None
        tex = self.texture("map_d", dmap, "raw", chan or "auto", scale=(opacity,) * 3)
        if get("d") is None and get("Tr") is None:
            if tex is None:
                return  # (a map_d that cannot be used, and no opacity written: nothing to say)
            self.kept["d_factor"] = "absent"  # (the texture alone: USD -> MTL writes no d 1)
        a = self.attr(self.shader, "inputs:opacity", self.T.Float)
        if tex is not None:
            self.connect(a, tex)
        else:
            a.default = f32(opacity)

    def displacement(self):
        disp = self.values.get("disp")
        if disp is not None:
            base, gain = (f32(x) for x in disp.option("mm"))
            tex = self.texture("disp", disp, "raw", "r", scale=(gain,) * 3, bias=(base,) * 3, fallback=None)
            if tex is not None:
                self.connect(self.attr(self.shader, "inputs:displacement", self.T.Float), tex)

    def keep_the_rest(self):
        """customData: every statement not written as an input (those with no input, those of the
        other workflow, Ns baked into a roughness map...) as written, the unknown ones verbatim, and
        for a connected map that USD -> MTL would not read back as written (baked, or options USD
        has no place for) the statement as written beside the asset that stands for it."""
        kept, lines = self.kept, self.lines
        for key in self.values:  # (customData is a dictionary: its order is USD's)
            row = st.BY_KEYWORD[key]
            if key in self.used or row.form == st.NAME:
                continue
            if row.form == st.MAP:  # the statement as written (options too), and the file relative to the output
                self.keep_text(key, lines[key].text)
                self.keep_file(key)
                continue
            text = lines[key].text  # a colour given as spectral or xyz: as written
            spelled = row.form == st.COLOR and text.split(None, 1)[0].lower() in ("spectral", "xyz")
            if spelled:
                self.keep_text(key, text)
            else:
                kept[key] = plain(self.values[key])
        for key, (asset, baked, channel) in self.connected.items():
            if baked or not self.read_back_as_written(key, channel):
                self.keep_text(key + "_written", lines[key].text)
                kept[key + "_asset"] = asset
                self.keep_file(key)
        for key, ln in lines.items():  # a keyword written another way (Kt for Tf, map_bump): back as written
            if ln.keyword != key:
                kept[key + "_keyword"] = display_text(ln.keyword)
        if self.blender:
            kept["convention"] = "blender"  # (USD -> MTL says so in the header, so the MTL reads the same)
        unknown = [display_text(ln.text and f"{ln.keyword} {ln.text}" or ln.keyword)
                   for ln in self.mat.unknown_statements()]
        if unknown:
            kept["unknown"] = unknown
        self.m.info["customData"] = {"mtlstudio": usd_values(kept)}
        self.report.kept[display_text(self.mat.name)] = sorted(
            k for k in kept if k not in ("mtl_name", "no_highlight", "convention", "specular_mapping", "unlit")
            and not k.endswith(("_file", "_bytes", "_written", "_asset", "_value", "_factor", "_keyword")))

    def keep_text(self, key: str, text: str):
        self.kept[key] = display_text(text)
        keep_bytes(self.kept, key, text)

    def keep_file(self, key: str):
        """Where a kept map's file is, relative to the output (in a usdz: packed with it)."""
        r = self.resolver.resolve(self.values[key].path)
        if not r.found:  # a file outside, not read: where a relative name points (a missing one
            name = self.values[key].path.replace("\\", "/")  # comes back as written)
            if r.status == OUTSIDE and not self.stage_dir and not name.startswith("/") and ":" not in name:
                where = os.path.normpath(os.path.join(self.resolver.root, name))
                self.kept[key + "_file"] = os.path.relpath(where, self.out_dir).replace(os.sep, "/")
            return
        try:
            self.kept[key + "_file"] = self.asset(r.path) if self.stage_dir else \
                os.path.relpath(r.path, self.out_dir).replace(os.sep, "/")
        except OSError as e:  # (a file that cannot be copied or converted for the package)
            self.warn(f"{key} '{display_text(self.values[key].path)}': {display_text(str(e))}; its file is not "
                      "packed")

    def not_connected(self, key: str, why: str) -> None:
        """A map whose file cannot be used: a warning saying why, and the statement as written (its
        options too) kept in customData.  Returns None (no texture)."""
        self.warn(f"{key} '{display_text(self.values[key].path)}': {why}; not connected (kept in customData)")
        self.used.add(key)
        self.keep_text(f"{key}_missing", self.lines[key].text)
        if self.resolver.resolve(self.values[key].path).status == OUTSIDE:
            self.keep_file(key)  # (where it is: USD -> MTL rebases the name to the new folder)

    def read_back_as_written(self, key: str, channel: str) -> bool:
        """Whether USD -> MTL gives this connected map's options back as they are written (the file
        name aside): the same statement, and no option USD has no place for."""
        tmap, text = self.values[key], self.lines[key].text
        extra = []
        if key == "norm" and tmap.option("bm") != 1.0:
            extra = [f"-bm {number_word(tmap.option('bm'))}"]
        elif key == "disp" and tuple(tmap.option("mm")) != (0.0, 1.0):
            extra = ["-mm " + " ".join(number_word(x) for x in tmap.option("mm"))]
        elif key == "map_d" and channel in ("a", "r"):
            extra = [f"-imfchan {'m' if channel == 'a' else 'r'}"]
        elif key in ("bump", "map_Ns", "refl"):
            return False  # (read back as norm / baked / Blender's roughness or metallic texture)
        words = text[: len(text) - len(tmap.path)].split()
        want = " ".join(option_words(extra, tmap.option("s"), tmap.option("o"), bool(tmap.option("clamp"))))
        return words == want.split() and text.endswith(tmap.path)

    def normal(self):
        Gf = self.Gf
        get = self.values.get
        norm, bump = get("norm"), get("bump")
        tmap, key = (norm, "norm") if norm is not None else (bump, "bump")
        if tmap is None:
            return
        bm = max(-FLT_MAX / 2, min(FLT_MAX / 2, float(tmap.option("bm"))))  # 2 * bm stays finite too
        r = self.resolver.resolve(tmap.path)
        path = None
        if r.found and key == "bump" and os.path.getsize(r.path) > 0:
            try:
                from mtlstudio.usd import bake

                kind, note = bake.bump_kind(r.path)
            except OSError:
                kind, note = "height", None  # (bake says it cannot read the file, and keeps the map)
            if note:
                self.warn(f"bump '{display_text(tmap.path)}': {note}")
            if kind == "height":
                path = self.bake(key, tmap, "normal", lambda target: bake.bake_normal(r.path, target, bm))
                if path is None:
                    return
                bm = 1.0
        out = self.texture(key, tmap, "raw", "rgb", scale=(2.0 * bm, 2.0 * bm, 2.0), bias=(-bm, -bm, -1.0),
                           file_path=path, fallback=(0.5, 0.5, 1.0, 1.0))
        if out is None:
            return
        tex = out.prim
        tex.attributes["inputs:scale"].default = Gf.Vec4f(2.0 * bm, 2.0 * bm, 2.0, 1.0)
        if "inputs:bias" not in tex.attributes:
            self.attr(tex, "inputs:bias", self.T.Float4, Gf.Vec4f(-bm, -bm, -1.0, 0.0))
        else:
            tex.attributes["inputs:bias"].default = Gf.Vec4f(-bm, -bm, -1.0, 0.0)
        self.connect(self.attr(self.shader, "inputs:normal", self.T.Normal3f), out)
