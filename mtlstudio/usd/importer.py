"""USD -> MTL: UsdPreviewSurface materials back to an MTL library, through the inverse of the
statement table's USD column (``mapping.rows_for``: roughness -> Ns by the same --roughness formula,
texture networks -> maps with -s / -o / -clamp / -bm / -mm), and what the export kept in
``customData``."""

from __future__ import annotations

import functools
import os

from mtlstudio.kinds import is_package
from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import display_text
from mtlstudio.usd.mapping import (FORMULA_RULES, GENERIC_RULES, IMPORT_INPUTS, ns_from_roughness, number_word,
                                   option_words, round7, rows_for, unkept_bytes)
from mtlstudio.usd.surface_network import connected_texture, st_transform
from mtlstudio.usd.surface_network import get as _get
from mtlstudio.usd.composition import check_composition
from mtlstudio.usd.import_checks import mtl_name_of, reads_back, unheld_inputs, unknown_lines, unlit_as_written
from mtlstudio.usd.surface_network import odd_inputs


def _texture(shader_input, fileless: list | None = None):
    """(UsdUVTexture shader, output name) connected to an input, or (None, None); a texture that
    names no file counts as none (and its input's name is added to ``fileless``)."""
    tex, out = connected_texture(shader_input)
    if tex is not None and not getattr(_get(tex, "file"), "path", ""):
        if fileless is not None:
            fileless.append(shader_input.GetBaseName())
        return None, None
    return tex, out


def _map_text(tex, out_dir, usd_dir, *, extra=()):
    """The value text of a map statement for a UsdUVTexture (one that names a file): options, then
    the file."""
    s, t = st_transform(tex)
    opts = option_words(extra, s, t, _get(tex, "wrapS") == "clamp")
    asset = _get(tex, "file")
    path = unpacked(asset.resolvedPath or os.path.join(usd_dir, asset.path), out_dir)
    rel = (os.path.relpath(path, out_dir) if os.path.isabs(path) else asset.path).replace(os.sep, "/")
    return " ".join(opts + [rel]), rel


@functools.lru_cache(maxsize=4)
def _open_package(package: str, stamp: tuple):
    """A usdz package opened once for all the textures taken out of it (``stamp``: its size and
    modification time, so a package written again is opened again); Python's zipfile reads a
    deflated entry too (the usdz spec stores them, but packages from elsewhere may not)."""
    import zipfile

    try:
        return zipfile.ZipFile(package)
    except (OSError, zipfile.BadZipFile):
        return None


def _package_entry(zf, inner: str) -> bytes | None:
    """An entry's bytes (at most the input size limit), or None.  Of two members of one name, the
    first, as usd-core reads it (Python's ``getinfo`` gives the last)."""
    from mtlstudio.mtl.resolver import MAX_FILE_BYTES

    info = next((i for i in zf.infolist() if i.filename == inner), None)
    if info is None:
        return None
    if info.file_size > MAX_FILE_BYTES:
        return None
    return zf.read(info)


def unpacked(path: str, out_dir: str) -> str:
    """A texture inside a usdz package (``/x/scene.usdz[textures/a.png]``) copied out to
    ``out_dir/scene_textures/textures/a.png`` (an MTL cannot point into a package); other paths as
    they are."""
    if not (path.endswith("]") and ".usdz[" in path):
        return path
    from mtlstudio.fileio import write_atomic

    package, inner = path[:-1].split("[", 1)
    parts = inner.replace("\\", "/").split("/")  # (an entry named with backslashes is a path too)
    if ".." in parts or inner.startswith(("/", "\\")) or "]" in inner or not all(parts):
        return path  # an entry that would land outside the folder it is copied to: not copied
    st = os.stat(package)
    zf = _open_package(package, (st.st_size, st.st_mtime_ns))
    data = _package_entry(zf, inner) if zf else None
    if data is None:
        return path
    folder = os.path.splitext(os.path.basename(package))[0] + "_textures"
    for k in range(1, 1000):
        # the folder of this package's name; where a file of that name holds other bytes (another
        # package of the same name, or this one changed since), the next free one: never another
        # package's texture, never a stale one, nothing overwritten
        target = os.path.join(out_dir, folder if k == 1 else f"{folder}-{k}", *parts)
        if not os.path.lexists(target):
            os.makedirs(os.path.dirname(target), exist_ok=True)
            write_atomic(target, bytes(data))
            return target
        if not os.path.islink(target) and os.path.isfile(target) and os.path.getsize(target) == len(data):
            with open(target, "rb") as f:
                if f.read() == data:
                    return target
    return path


def _rebased(key: str, text: str, file: str | None, usd_path: str, out_dir: str) -> str:
    """A map statement kept as written, its file name made relative to the new MTL's folder when the
    export recorded where the file is (relative to the USD file; in a usdz, inside the package,
    and copied out of it)."""
    from mtlstudio.mtl.document import parse

    if not file or not isinstance(file, str):
        return text
    tmap = parse(f"newmtl m\n{key} {text}\n".encode("utf-8", "surrogateescape")).materials[0].get(key)
    if tmap is None or not text.endswith(tmap.path):
        return text
    usd_dir = os.path.dirname(os.path.abspath(usd_path))
    where = os.path.join(usd_dir, file)
    if is_package(usd_path):
        where = unpacked(f"{os.path.abspath(usd_path)}[{file}]", out_dir)
        if where.endswith("]"):
            return text  # (not in the package)
    new = os.path.relpath(where, out_dir).replace(os.sep, "/")
    return text[: len(text) - len(tmap.path)] + new


class _Reader:
    """Reads one UsdPreviewSurface back into MTL values and map texts."""

    def __init__(self, shader, out_dir: str, usd_dir: str, roughness: str, *, producer: str = "",
                 ours: bool = True):
        self.sh, self.out_dir, self.usd_dir, self.roughness = shader, out_dir, usd_dir, roughness
        self.values: dict = {}
        self.maps: dict = {}
        self.assets: dict = {}  # map statement -> the asset path its texture names, as authored
        self.blender = producer == "blender"
        self.spec_wf = _get(shader, "useSpecularWorkflow")
        if self.spec_wf is None and not ours and not self.blender:
            # (the schema's default: metallic; written as Pr / Pm, not an Ns invented from roughness.
            # Blender's files are metallic too, but its roughness is its OBJ exporter's Ns, and back)
            self.spec_wf = 0
        self.fileless: list[str] = []  # inputs fed by a UsdUVTexture that names no file (Blender's missing images)
        self.unreadable: list = []  # (map, text): a file name that would not read back as itself
        self.missing: list = []  # (map, asset path): a texture whose file is not there (kept as written)

    def texture(self, inp: str):
        return _texture(self.sh.GetInput(inp), self.fileless)

    def map_text(self, tex, extra=(), *, key):
        asset = _get(tex, "file")
        self.assets[key] = asset.path if asset is not None else None
        if asset is not None and asset.path and not asset.resolvedPath:
            self.missing.append((key, asset.path))
        text, file = _map_text(tex, self.out_dir, self.usd_dir, extra=extra)
        if not reads_back(key, text, file):
            self.unreadable.append((key, file))
        return text

    def read(self):
        for inp in IMPORT_INPUTS:
            rows = rows_for(inp)
            generic = [r for r in rows if r.usd.rule in GENERIC_RULES]
            rules = [r.usd.rule for r in rows if r.usd.rule in FORMULA_RULES]
            metallic_rows = any(r.usd.workflow == "metallic" for r in generic)
            if rules and not (metallic_rows and self.spec_wf == 0):
                getattr(self, FORMULA_RULES[rules[0]][1])()
            else:
                self.generic(inp, generic)
        for key, _ in self.unreadable:
            self.maps.pop(key, None)
        return self.values, self.maps, self.assets, self.fileless

    def generic(self, inp: str, rows):
        value_row = next((r for r in rows if r.usd.rule != "texture"), None)
        tex_row = next((r for r in rows if r.usd.rule == "texture"), None)
        tex, _ = self.texture(inp) if tex_row is not None else (None, None)
        if tex is not None:
            self.maps[tex_row.keyword] = self.map_text(tex, key=tex_row.keyword)
            if tex_row.usd.factor:  # the export scales the texture by its factor statement
                scale = _get(tex, "scale")
                rgb = tuple(scale)[:3] if scale is not None else (1.0, 1.0, 1.0)
                self.values[tex_row.usd.factor] = rgb if value_row is None or value_row.usd.rule == "colour" \
                    else float(rgb[0])
            return
        value = _get(self.sh, inp)
        if value_row is None or value is None or (value_row.usd.workflow == "metallic" and self.spec_wf == 1):
            return
        self.values[value_row.keyword] = tuple(value) if value_row.usd.rule == "colour" else float(value)

    def specular_to_ks(self):
        """specularColor (and its texture) as Ks as it is; ``_specular_as_written`` then undoes the
        export's formula where the layer says which it was.  Blender writes its Principled
        "Specular" as ``float inputs:specular`` (not in the schema), which is its OBJ exporter's Ks."""
        if self.blender and _get(self.sh, "specularColor") is None and not self.texture("specularColor")[0]:
            tex, _ = self.texture("specular")
            if tex is not None:
                self.maps["map_Ks"] = self.map_text(tex, key="map_Ks")
            level = _get(self.sh, "specular")
            if isinstance(level, (int, float)) and not isinstance(level, bool):
                self.values["Ks"] = (float(level),) * 3
            return
        tex, _ = self.texture("specularColor")
        if tex is not None:
            self.maps["map_Ks"] = self.map_text(tex, key="map_Ks")
            scale = _get(tex, "scale")
            self.values["Ks"] = tuple(scale)[:3] if scale is not None else (1.0, 1.0, 1.0)
        elif _get(self.sh, "specularColor") is not None:
            self.values["Ks"] = tuple(float(c) for c in _get(self.sh, "specularColor"))

    def roughness_to_ns(self):
        tex, _ = self.texture("roughness")
        if tex is not None:
            self.maps["map_Ns"] = self.map_text(tex, key="map_Ns")
        elif _get(self.sh, "roughness") is not None:
            r = float(_get(self.sh, "roughness"))
            self.values["Ns"] = ns_from_roughness(r, self.roughness, self.values.get("Ks", (1.0, 1.0, 1.0)))

    def opacity(self):
        tex, out = self.texture("opacity")
        if tex is not None:
            chan = {"a": ["-imfchan m"], "r": ["-imfchan r"]}.get(out, [])
            self.maps["map_d"] = self.map_text(tex, extra=chan, key="map_d")
            scale = _get(tex, "scale")  # the export scales the opacity texture by d
            self.values["d"] = float(scale[0]) if scale is not None else 1.0
        elif _get(self.sh, "opacity") is not None:
            self.values["d"] = float(_get(self.sh, "opacity"))

    def normal(self):
        tex, _ = self.texture("normal")
        if tex is not None:
            scale = _get(tex, "scale")
            bm = float(scale[0]) / 2.0 if scale is not None else 1.0
            self.maps["norm"] = self.map_text(tex, extra=[f"-bm {number_word(bm)}"] if bm != 1.0 else [], key="norm")

    def displacement(self):
        tex, _ = self.texture("displacement")
        if tex is not None:
            scale, bias = _get(tex, "scale"), _get(tex, "bias")
            gain = float(scale[0]) if scale is not None else 1.0
            base = float(bias[0]) if bias is not None else 0.0
            mm = [f"-mm {number_word(base)} {number_word(gain)}"] if (base, gain) != (0.0, 1.0) else []
            self.maps["disp"] = self.map_text(tex, extra=mm, key="disp")


def _as_written(maps: dict, assets: dict, kept: dict, usd_path: str, out_dir: str) -> None:
    """Maps the export could not write as they were (baked, or with options USD has no place for)
    back as the statements written, where their texture is still the asset the export wrote: a
    baked roughness as ``map_Ns`` with its own file, a baked normal as ``bump -bm 0.8 h.png``."""
    for key in [k[: -len("_written")] for k in kept if k.endswith("_written")]:
        asset = kept.get(key + "_asset")
        # the map read from a texture of that asset: of the same statement first (one packed image
        # can feed roughness and metallic), each taken once
        candidates = sorted((k for k, a in assets.items() if a is not None and a == asset), key=lambda k: k != key)
        if not candidates or st.BY_KEYWORD.get(key) is None:
            continue  # the texture was changed in USD since: what USD says wins
        stands_for = candidates[0]
        del assets[stands_for]
        maps.pop(stands_for, None)
        maps[key] = _rebased(key, kept[key + "_written"], kept.get(key + "_file"), usd_path, out_dir)


def _respell(m, key: str, spelling) -> None:
    """The statement ``key`` written with the keyword the MTL had (``Kt`` for ``Tf``), where that is
    a spelling of the same statement (customData is anybody's text: anything else is ignored)."""
    row = st.BY_KEYWORD.get(key)
    ln = m.find_line(key) if row is not None else None
    if ln is None or not isinstance(spelling, str) or st.lookup(spelling) is not row or spelling == ln.keyword \
            or any(c.isspace() for c in spelling):
        return
    text = ln.text
    m.remove(key)
    m.append_verbatim(f"{spelling} {text}" if text else spelling)


def _specular_as_written(values: dict, surface, kept: dict) -> None:
    """Ks as the MTL had it, where the layer says the export's Ks formula (``specular_mapping``):
    the kept Ks where specularColor (or its texture's scale) is still what the export wrote, else
    the formula's inverse of what USD says now, at the roughness it has now."""
    from mtlstudio.usd.mapping import f32, ks_from_specular

    mode = kept.pop("specular_mapping", None)
    written = kept.pop("specularColor_value", None)
    original = kept.pop("Ks_value", None)
    if mode is None or "Ks" not in values:
        return
    now = values["Ks"]
    if written is not None and all(f32(float(a)) == f32(float(b)) for a, b in zip(now, written)):
        values["Ks"] = tuple(float(c) for c in original) if original is not None else (1.0, 1.0, 1.0)
        return
    rough = _get(surface, "roughness")
    values["Ks"] = ks_from_specular(now, 0.5 if rough is None else float(rough), "fitted" if mode != "literal"
                                    else "literal", blender=mode == "blender")


def _factors_as_written(values: dict, maps: dict, kept: dict) -> None:
    """A map's factor statement as the MTL had it, where the texture's scale is still the one the
    export gave it (1): none when the MTL had none (map_Kd alone, map_d without d), 0 0 0 where it
    was black (Maya writes Kd 0 0 0 beside map_Kd)."""
    for key in [k[: -len("_factor")] for k in kept if k.endswith("_factor")]:
        how = kept.pop(key + "_factor")
        v = values.get(key)
        one = v == (1.0, 1.0, 1.0) or v == 1.0
        if not one or not any(st.BY_KEYWORD[m].usd.factor == key or (key == "d" and m == "map_d") for m in maps
                              if st.BY_KEYWORD.get(m) is not None):
            continue  # (changed in USD since, or the map is gone: what USD says wins)
        if how == "absent":
            values.pop(key, None)
        elif how == "black":
            values[key] = (0.0, 0.0, 0.0) if isinstance(v, tuple) else 0.0


def _values_as_written(values: dict, surface, kept: dict) -> None:
    """Statements the export turned into an input by a formula (Ns -> roughness, d and Tr ->
    opacity) back as written, where the input still has the value the export gave it (the
    formula's inverse in float32 would give 323.9999 for Ns 324, and d for Tr)."""
    from mtlstudio.usd.mapping import f32

    for inp, keys, inverse in (("roughness", ("Ns",), ("Ns",)), ("opacity", ("d", "Tr"), ("d",))):
        authored = kept.pop(inp + "_value", None)
        written = {k: kept.pop(k + "_value") for k in keys if k + "_value" in kept}
        tex, _ = _texture(surface.GetInput(inp))
        now = _get(tex, "scale")[0] if tex is not None and _get(tex, "scale") is not None else _get(surface, inp)
        if authored is None or now is None or f32(float(now)) != f32(float(authored)):
            continue  # changed in USD since: what USD says wins
        for k in inverse:
            values.pop(k, None)
        values.update(written)


def _material_bytes(name: str, values: dict, maps: dict, kept: dict, usd_path: str, out_dir: str,
                    warnings: list, comments: list = ()) -> bytes:
    """One material of the new library, as its own small document (so a library of thousands is
    written in linear time): the network's values, then what customData kept, in table order; maps
    after them; unknown statements verbatim at the end.  A value that would not be exactly one
    statement (a line break, a trailing backslash, a '#': customData is anybody's text) is left
    out with a warning; a name that cannot be one leaves the material out."""
    from mtlstudio.mtl.document import EditError, parse

    def put(edit, key, value):
        try:
            edit(key, value)
        except (EditError, TypeError, ValueError) as e:
            warnings.append(f"material '{display_text(name)}': {key} not written: {display_text(str(e))}")

    doc = parse(b"newmtl\n" if name == "" else b"")  # (a nameless material, as Blender writes `newmtl `)
    try:
        m = doc.materials[0] if name == "" else doc.add_material(name)
    except EditError as e:
        warnings.append(f"a material not written: {display_text(str(e))}")
        return b""
    spelled = {}  # colours kept as written (spectral / xyz)
    for row in st.STATEMENTS:
        key = row.keyword
        if key not in kept or row.form == st.NAME:
            continue
        v = kept[key]
        if row.form == st.MAP:
            maps.setdefault(key, _rebased(key, v, kept.get(key + "_file"), usd_path, out_dir))
        elif isinstance(v, str) and row.form == st.COLOR:
            spelled[key] = v
        else:
            values.setdefault(key, tuple(v) if hasattr(v, "__len__") and not isinstance(v, str) else v)
    for key, v in kept.items():
        if key.endswith("_missing") and isinstance(v, str):
            k = key[: -len("_missing")]
            maps.setdefault(k, _rebased(k, v, kept.get(k + "_file"), usd_path, out_dir))
    for row in st.STATEMENTS:
        if row.keyword in values and row.form != st.MAP:
            put(m.set, row.keyword, round7(values[row.keyword]))
        elif row.keyword in spelled:
            put(lambda k, t: m.set_text(k, t, as_written=True), row.keyword, spelled[row.keyword])
    for key, text in maps.items():
        put(lambda k, t: m.set_text(k, t, as_written=True), key, text)
    for key in [k[: -len("_keyword")] for k in kept if k.endswith("_keyword")]:
        _respell(m, key, kept[key + "_keyword"])
    for line in unknown_lines(kept.get("unknown", ()), name, warnings):
        put(lambda _, text: m.append_verbatim(text), "an unknown statement", line)
    for line in comments:  # (what an MTL has no statement for: said, not lost)
        put(lambda _, text: m.append_verbatim(text), "a comment", line)
    return doc.write()


def usd_to_mtl(usd_path: str, out_path: str, *, roughness: str | None = None, allow_outside: bool = False,
               convention: str = "auto") -> list[str]:
    """Write the USD file's UsdPreviewSurface materials as an MTL library; returns warnings.
    ``roughness``: the Ns formula (None: Blender's for a file Blender wrote, else beckmann);
    ``convention``: whose habits the file has (``auto``: from its metadata, ``import_checks.producer``).
    Raises ``CompositionError`` for a file that pulls in a layer from outside its folder."""
    from pxr import Usd

    from mtlstudio.fileio import write_atomic
    from mtlstudio.usd.import_checks import Unheld, producer

    from mtlstudio.usd.surface_network import material_prims

    check_composition(usd_path, allow_outside=allow_outside)
    stage = Usd.Stage.Open(usd_path)
    made_by = producer(stage, convention)
    roughness = roughness or ("blender" if made_by == "blender" else "beckmann")
    unheld = Unheld()
    usd_dir = os.path.dirname(os.path.abspath(usd_path))
    out_dir = os.path.dirname(os.path.abspath(out_path))
    source = os.path.basename(usd_path).encode("utf-8", "surrogateescape")
    parts = [b"# converted from " + source + b" by mtlstudio\n"]
    warnings = []
    blender = False

    for prim in material_prims(stage):  # (those only under instanceable prims too)
        material, said_blender = _material_of(prim, _Context(out_dir, usd_dir, usd_path, roughness, made_by, unheld),
                                              warnings)
        blender |= said_blender
        if material:
            parts.append(b"\n" + material)
    if unheld.line():
        warnings.append(unheld.line())
    blender |= made_by == "blender"  # (its roughness is Blender's: map_Ns, too, is a roughness image)
    if blender:  # maps written by Blender's conventions: a header that says so (and --convention auto reads)
        parts[0] = b"# Blender MTL File conventions (map_Ns is roughness, refl is metallic): converted from " + \
            source + b" by mtlstudio\n"
    write_atomic(out_path, b"".join(parts))
    return warnings


class _Context:
    """What every material of one USD -> MTL conversion shares."""

    def __init__(self, out_dir, usd_dir, usd_path, roughness, producer, unheld):
        self.out_dir, self.usd_dir, self.usd_path, self.roughness = out_dir, usd_dir, usd_path, roughness
        self.producer, self.unheld = producer, unheld


def _material_of(prim, cx: _Context, warnings: list) -> tuple:
    """``(the material's MTL bytes, whether customData says Blender's conventions)``."""
    from pxr import UsdShade

    surface = UsdShade.Material(prim).ComputeSurfaceSource()[0]
    ours = "mtlstudio" in prim.GetCustomData()
    kept = unkept_bytes(dict(prim.GetCustomData().get("mtlstudio", {})))
    blender = kept.pop("convention", None) == "blender"
    kept.pop("mtl_name", None)
    name = mtl_name_of(prim)
    values, maps, comments = {}, {}, []
    if not surface or surface.GetIdAttr().Get() != "UsdPreviewSurface":
        warnings.append(f"{prim.GetPath()}: no UsdPreviewSurface; written without values")
    else:
        reader = _Reader(surface, cx.out_dir, cx.usd_dir, cx.roughness, producer=cx.producer, ours=ours)
        values, maps, assets, fileless = reader.read()
        comments = unheld_inputs(surface, name, cx.unheld)
        odd = odd_inputs(surface)
        if odd:
            warnings.append(f"material '{display_text(name)}': inputs {', '.join(odd)} are not of "
                            "UsdPreviewSurface's types; read as unset")
        for key, file in reader.unreadable:
            warnings.append(f"material '{display_text(name)}': {key} '{display_text(file)}': a file name an MTL "
                            "cannot hold (it would read back as another file: words of it are texture options); "
                            "not written")
        if reader.missing:
            said = ", ".join(f"{key} '{display_text(path)}'" for key, path in dict.fromkeys(reader.missing))
            warnings.append(f"material '{display_text(name)}': texture file not found: {said}; kept as written")
        if fileless:
            warnings.append(f"material '{display_text(name)}': a texture names no file (of "
                            f"{', '.join(dict.fromkeys(fileless))}); its value is written instead")
        if kept.pop("no_highlight", False) and values.get("Ks") == (0.0, 0.0, 0.0):
            del values["Ks"]  # the export's black specularColor for illum 0 / 1: not a statement of the MTL
        if kept.pop("unlit", False):
            unlit_as_written(values, maps, assets)
        _as_written(maps, assets, kept, cx.usd_path, cx.out_dir)
        _values_as_written(values, surface, kept)
        _specular_as_written(values, surface, kept)
        _factors_as_written(values, maps, kept)
    return _material_bytes(name, values, maps, kept, cx.usd_path, cx.out_dir, warnings, comments), blender
