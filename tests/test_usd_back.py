"""USD -> MTL brings back what went in: every statement mtlstudio wrote to USD comes back with the
same value (float32 precision), the same options and a file that resolves to the same bytes, in
usda and in usdz; names byte for byte in the file's own encoding."""

from __future__ import annotations

import hashlib
import os
import shutil
import zlib

import pytest

from helpers import SAMPLES, corpus_files
from mtlstudio.batch.convert import Task, convert_one
from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import parse
from mtlstudio.mtl.resolver import FileResolver
from mtlstudio.usd.mapping import round7


def _png(w=2, h=2, rgb=(200, 100, 50)) -> bytes:
    import struct

    raw = b"".join(b"\0" + bytes(rgb) * w for _ in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


QUIRKS = (b"# statements that did not come back before\n"
          b"newmtl shader_ball\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 250\nPr 0.3\nPm 1\n"  # 3ds Max metallic
          b"newmtl baked\nKd 1 1 1\nNs 250\nmap_Ns rough.png\nbump -bm 0.8 height.png\n"
          b"newmtl options\nmap_Kd -colorspace sRGB -s 2 2 1 -bm 0.3 -cc on -blendu off colour.png\n"
          b"map_Ka -o 0.5 0.5 0 ambient.png\nmap_Ks -o 0.5 0.5 -clamp on gone.png\nrefl -type sphere colour.png\n"
          b"newmtl Terraind\xe6k\nKd 1 0 0\nmap_Kd Terr\xe6n.png\n"
          b"newmtl plain\nKd 0.2 0.4 0.6\nKs 0.1 0.1 0.1\nNs 32\nd 0.5\nillum 2\nmap_Kd -s 2 2 colour.png\n"
          b"norm -bm 0.5 normal.png\nmap_d -imfchan m alpha.png\n")


def _library(folder) -> str:
    os.makedirs(folder, exist_ok=True)
    for name, rgb in ((b"rough.png", (90, 90, 90)), (b"height.png", (128, 128, 128)), (b"colour.png", (200, 100, 50)),
                      (b"ambient.png", (10, 20, 30)), (b"Terr\xe6n.png", (1, 2, 3)), (b"normal.png", (128, 128, 255)),
                      (b"alpha.png", (255, 255, 255))):
        with open(os.path.join(os.fsencode(folder), name), "wb") as f:
            f.write(_png(rgb=rgb))
    path = os.path.join(folder, "quirks.mtl")
    with open(path, "wb") as f:
        f.write(QUIRKS)
    return path


def _digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def statements(path: str, allow_outside: bool = True) -> dict:
    """{(material name, keyword): comparable value} of an MTL file; a map's file by its bytes
    (found from the MTL's folder; ``allow_outside``: also in the folders above it)."""
    with open(path, "rb") as f:
        doc = parse(f.read())
    res = FileResolver(os.path.dirname(os.path.abspath(path)), allow_outside=allow_outside)
    out = {}
    for m in doc.materials:
        for ln in m.lines:
            if ln.key is None or ln.value is None or st.BY_KEYWORD[ln.key].form == st.NAME:
                continue
            v = ln.value
            if hasattr(v, "options"):
                r = res.resolve(v.path)
                opts = {k: (round7(tuple(x)) if isinstance(x, tuple) else round7(x)) for k, x in v.options.items()}
                v = (_digest(r.path) if r.found else v.path, tuple(sorted(opts.items())),
                     ln.text[: len(ln.text) - len(v.path)].split())
            else:
                v = round7(tuple(v) if isinstance(v, (list, tuple)) else v)
            out[(m.name, ln.key)] = v
    return out


def back(src: str, tmp, fmt: str) -> str:
    usd = os.path.join(tmp, fmt, os.path.splitext(os.path.basename(src))[0] + "." + fmt)
    os.makedirs(os.path.dirname(usd), exist_ok=True)
    os.makedirs(os.path.join(tmp, fmt + "-back"), exist_ok=True)
    r = convert_one(Task.of(src, usd, format=fmt, roughness="beckmann", force=True))
    assert r.ok or r.wrote, r.messages
    mtl = os.path.join(tmp, fmt + "-back", os.path.splitext(os.path.basename(src))[0] + ".mtl")
    r = convert_one(Task.of(usd, mtl, roughness="beckmann", force=True))
    assert r.ok, r.messages
    return mtl


def _compare(src, mtl, inside=False):
    """(statements of src, those that did not come back); ``inside``: the new MTL's files must
    resolve from its own folder (a usdz's textures are copied out beside it)."""
    want, got = statements(src), statements(mtl, allow_outside=not inside)
    lost = {k: (v, got.get(k)) for k, v in want.items() if got.get(k) != v}
    return len(want), lost


@pytest.mark.parametrize("fmt", ["usda", "usdz"])
def test_every_statement_comes_back(tmp_path, fmt):
    src = _library(str(tmp_path / "in"))
    n, lost = _compare(src, back(src, str(tmp_path), fmt), inside=fmt == "usdz")
    assert n > 20 and not lost, lost


def test_a_latin1_name_comes_back_byte_for_byte(tmp_path):
    src = _library(str(tmp_path / "in"))
    with open(back(src, str(tmp_path), "usda"), "rb") as f:
        data = f.read()
    assert b"\nnewmtl Terraind\xe6k\n" in data and b"Terraind\xc3\xa6k" not in data


def test_a_texture_changed_in_usd_wins_over_the_statement_kept(tmp_path):
    """The statement kept as written stands for the asset the export wrote; once a USD author
    points the texture elsewhere, the MTL follows USD."""
    src = _library(str(tmp_path / "in"))
    usd = str(tmp_path / "q.usda")
    assert convert_one(Task.of(src, usd, roughness="beckmann", force=True)).ok is not None
    with open(usd, encoding="utf-8") as f:
        text = f.read()
    assert "@../in/colour.png@" in text or "@in/colour.png@" in text
    shutil.copy(os.path.join(tmp_path, "in", "ambient.png"), tmp_path / "other.png")
    text = text.replace("asset inputs:file = @in/colour.png@", "asset inputs:file = @other.png@", 1)
    with open(usd, "w", encoding="utf-8") as f:
        f.write(text)
    (tmp_path / "back").mkdir()
    mtl = str(tmp_path / "back" / "q.mtl")
    assert convert_one(Task.of(usd, mtl, roughness="beckmann", force=True)).ok
    got = statements(mtl)
    assert got[("options", "map_Kd")][0] == _digest(tmp_path / "other.png")


CORPUS = corpus_files()


@pytest.mark.skipif(not CORPUS, reason="the shared corpus (../shared/corpus) is not here")
@pytest.mark.parametrize("fmt", ["usda", "usdz"])
def test_corpus_statements_come_back(tmp_path, fmt):
    total, lost_all = 0, {}
    for k, src in enumerate(CORPUS):
        n, lost = _compare(src, back(src, str(tmp_path / str(k)), fmt), inside=fmt == "usdz")
        total += n
        lost_all.update({(os.path.basename(src), *key): v for key, v in lost.items()})
    print(f"{fmt}: {total - len(lost_all)} of {total} statements come back identical")
    assert not lost_all, lost_all


def test_a_texture_that_names_no_file_is_a_warning_not_a_crash(tmp_path):
    """Blender writes a UsdUVTexture without inputs:file for every missing image: USD -> MTL and
    the USD look both read the input's value instead (one warning), never 'NoneType has no path'."""
    usda = tmp_path / "fileless.usda"
    usda.write_text('#usda 1.0\ndef Material "M"\n{\n    token outputs:surface.connect = </M/P.outputs:surface>\n'
                    '    def Shader "P"\n    {\n        uniform token info:id = "UsdPreviewSurface"\n'
                    '        color3f inputs:diffuseColor = (0.5, 0.2, 0.1)\n'
                    '        color3f inputs:diffuseColor.connect = </M/T.outputs:rgb>\n        token outputs:surface\n'
                    '    }\n    def Shader "T"\n    {\n        uniform token info:id = "UsdUVTexture"\n'
                    '        float3 outputs:rgb\n    }\n}\n')
    mtl = tmp_path / "back" / "fileless.mtl"
    mtl.parent.mkdir()
    r = convert_one(Task.of(str(usda), str(mtl)))
    assert r.ok, r.messages
    assert [d.message for d in r.messages] == ["material 'M': a texture names no file (of diffuseColor); its value "
                                               "is written instead"]
    assert parse(mtl.read_bytes()).materials[0].get("Kd").rgb == (0.5, 0.2, 0.1)
    from mtlstudio.usd.look import usd_surfaces

    ((name, surf),) = usd_surfaces(str(usda))
    assert name == "M" and surf.textures == {} and surf.value("diffuseColor") == pytest.approx((0.5, 0.2, 0.1))


@pytest.mark.parametrize("lines, opacity", [(b"illum 2\nd 0\n", 1.0), (b"d 0\n", 1.0), (b"illum 4\nd 0\n", 0.0)])
def test_d_0_on_an_opaque_illum_is_exported_opaque_and_comes_back_as_written(tmp_path, lines, opacity):
    from pxr import Usd, UsdShade

    src = tmp_path / "dz.mtl"
    src.write_bytes(b"newmtl a\nKd 0.5 0.5 0.5\n" + lines)
    usd, back = tmp_path / "dz.usda", tmp_path / "back" / "dz.mtl"
    back.parent.mkdir()
    assert convert_one(Task.of(str(src), str(usd))).ok
    stage = Usd.Stage.Open(str(usd))  # (held: a prim is valid only while its stage lives)
    shader = UsdShade.Shader(stage.GetPrimAtPath("/dz/Materials/a/PreviewSurface"))
    assert shader.GetInput("opacity").Get() == opacity
    assert convert_one(Task.of(str(usd), str(back))).ok
    assert parse(back.read_bytes()).materials[0].get("d").factor == 0.0


def test_usd_back_to_mtl_gives_back_what_went_in(tmp_path):
    """Maya's Kd 0 0 0 beside map_Kd, the nameless material, Kt (not Tf), map_d without d (no d 1
    added), map_Kd without Kd (no Kd 1 1 1 added), -imfchan r, Tr beside d under Blender's header, and
    maps that point outside or at nothing, rebased to the new folder."""
    lib = tmp_path / "lib"
    lib.mkdir()
    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), lib / "tex.png")
    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "cube.png")
    src = lib / "a.mtl"
    src.write_bytes(b"newmtl maya\nKd 0 0 0\nmap_Kd tex.png\nnewmtl\nKd 0.5 0.5 0.5\nnewmtl kt\nKt 0.5 0.5 0.5\n"
                    b"newmtl md\nmap_d gone.png\nnewmtl chan\nmap_d -imfchan r tex.png\nnewmtl alone\nmap_Kd tex.png\n"
                    b"newmtl out\nmap_Kd ../cube.png\nnewmtl both\nd 0.5\nTr 0.5\n")
    usd = tmp_path / "usd" / "a.usda"
    usd.parent.mkdir()
    back = tmp_path / "back" / "deeper" / "a.mtl"
    back.parent.mkdir(parents=True)
    assert convert_one(Task.of(str(src), str(usd))).ok is not None
    assert convert_one(Task.of(str(usd), str(back))).ok
    doc = parse(back.read_bytes())
    text = {m.display_name: [(ln.keyword, ln.text) for ln in m.lines if ln.key is not None and ln.key != "newmtl"]
            for m in doc.materials}
    assert text["maya"] == [("Kd", "0 0 0"), ("map_Kd", "../../lib/tex.png")]
    assert [m.name for m in doc.materials][1] == "" and text[""] == [("Kd", "0.5 0.5 0.5")]
    assert text["kt"] == [("Kt", "0.5 0.5 0.5")]
    assert text["md"] == [("map_d", "gone.png")]  # (missing: as written)
    assert text["chan"] == [("map_d", "-imfchan r ../../lib/tex.png")]
    assert text["alone"] == [("map_Kd", "../../lib/tex.png")]
    assert text["out"] == [("map_Kd", "../../cube.png")]
    assert (back.parent / "../../cube.png").resolve() == (tmp_path / "cube.png").resolve()
    assert text["both"] == [("d", "0.5"), ("Tr", "0.5")]


def test_tr_beside_d_comes_back_under_the_blender_convention_too(tmp_path):
    src = tmp_path / "bl.mtl"
    src.write_bytes(b"# Blender 4.2.0 MTL File: 'None'\nnewmtl m\nKd 0.8 0.8 0.8\nd 0.5\nTr 0.5\nNs 250\n")
    usd, back = tmp_path / "bl.usda", tmp_path / "back" / "bl.mtl"
    back.parent.mkdir()
    assert convert_one(Task.of(str(src), str(usd))).ok and convert_one(Task.of(str(usd), str(back))).ok
    mat = parse(back.read_bytes()).materials[0]
    assert (mat.get("d").factor, mat.get("Tr"), mat.get("Ns")) == (0.5, 0.5, 250.0)


def test_a_specular_color_changed_in_usd_comes_back_through_the_formula(tmp_path):
    """Ks comes back as written while USD still has the export's specularColor; after an edit in
    USD, as the fitted formula's inverse of the new value at the roughness the layer has."""
    from pxr import Gf, Usd, UsdShade

    from mtlstudio.cli import main
    from mtlstudio.usd.mapping import ks_from_specular

    src = tmp_path / "s.mtl"
    src.write_bytes(b"newmtl m\nKd 0.5 0.5 0.5\nKs 0.3 0.2 0.1\nNs 40\n")
    usda = tmp_path / "usd" / "s.usda"
    assert main(["convert", str(src), "-o", str(usda.parent)]) == 0
    assert main(["convert", str(usda), "-o", str(tmp_path / "back")]) == 0
    assert b"Ks 0.3 0.2 0.1\n" in (tmp_path / "back" / "s.mtl").read_bytes()
    stage = Usd.Stage.Open(str(usda))
    sh = UsdShade.Shader(stage.GetPrimAtPath("/s/Materials/m/PreviewSurface"))
    sh.GetInput("specularColor").Set(Gf.Vec3f(0.02, 0.02, 0.02))
    stage.GetRootLayer().Save()
    rough = sh.GetInput("roughness").Get()
    assert main(["convert", str(usda), "-o", str(tmp_path / "back2")]) == 0
    ks = parse((tmp_path / "back2" / "s.mtl").read_bytes()).materials[0]["Ks"]
    assert tuple(ks.rgb) == pytest.approx(ks_from_specular((0.02,) * 3, rough), rel=1e-5)


@pytest.mark.parametrize("unknown, lines, warned", [
    ('"foo bar baz"', ["foo bar baz"], None),  # a lone string: one line, not one line per character
    ('["Kd 9 9 9", "foo 1"]', ["foo 1"], "is a Kd statement: not written"),  # a known statement would override Kd
])
def test_custom_data_unknown_is_validated(tmp_path, capsys, unknown, lines, warned):
    """Hardening I4: what comes back through customData 'unknown' is checked."""
    from mtlstudio.cli import main

    usda = tmp_path / "u.usda"
    usda.write_text(f"""#usda 1.0
def Material "M" (
    customData = {{
        dictionary mtlstudio = {{
            string mtl_name = "m"
            {"string[]" if unknown.startswith("[") else "string"} unknown = {unknown}
        }}
    }}
)
{{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0.5, 0.25, 0.125)
        token outputs:surface
    }}
}}
""")
    code = main(["convert", str(usda), "-o", str(tmp_path / "back")])
    err = capsys.readouterr().err
    assert code == 0
    doc = parse((tmp_path / "back" / "u.mtl").read_bytes())
    m = doc.materials[0]
    assert [ln.raw.strip() for ln in m.unknown_statements()] == lines
    assert tuple(m["Kd"].rgb) == (0.5, 0.25, 0.125)
    assert (warned in err) if warned else "unknown" not in err


def test_an_asset_path_an_mtl_cannot_hold_is_not_written_as_another(tmp_path, capsys):
    """Hardening I3: @tex.png -bm 5@ would come back as the file tex.png with the option -bm 5
    (MTL has no quoting): left out with a warning; a plain name with spaces still comes back."""
    from mtlstudio.cli import main

    for name in ("tex.png -bm 5", "my tex.png"):
        (tmp_path / name).write_bytes(_png())
    usda = tmp_path / "t.usda"
    usda.write_text("""#usda 1.0
def Material "M"
{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/A.outputs:rgb>
        color3f inputs:emissiveColor.connect = </M/B.outputs:rgb>
        token outputs:surface
    }
    def Shader "A"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @tex.png -bm 5@
        float3 outputs:rgb
    }
    def Shader "B"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @my tex.png@
        float3 outputs:rgb
    }
}
""")
    assert main(["convert", str(usda), "-o", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    m = parse((tmp_path / "t.mtl").read_bytes()).materials[0]
    assert m.get("map_Kd") is None and "map_Kd 'tex.png -bm 5': a file name an MTL cannot hold" in err
    assert m.get("map_Ke").path == "my tex.png"


def test_of_two_package_members_of_one_name_the_first_is_read(tmp_path):
    """Hardening U10: a usdz with two members named textures/a.png: usd-core reads the first, and so
    do the preview and USD -> MTL (Python's zipfile would give the last)."""
    import warnings
    import zipfile

    from mtlstudio.usd.importer import unpacked

    pkg = tmp_path / "dup.usdz"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (zipfile warns of the duplicate name)
        with zipfile.ZipFile(pkg, "w", zipfile.ZIP_STORED) as z:
            z.writestr("dup.usda", "#usda 1.0\n")
            z.writestr("textures/a.png", b"first")
            z.writestr("textures/a.png", b"second")
    out = unpacked(f"{pkg}[textures/a.png]", str(tmp_path / "out"))
    with open(out, "rb") as f:
        assert f.read() == b"first"


def test_materials_under_instanceable_prims_come_back(tmp_path, capsys):
    """Hardening U14: a material that exists only inside an instanced prototype was dropped (an
    empty MTL, rc 0); now it comes back once, and renders."""
    from mtlstudio.cli import main

    usda = tmp_path / "inst.usda"
    usda.write_text("""#usda 1.0
(
    defaultPrim = "World"
)
class Xform "Proto"
{
    def Material "Red"
    {
        token outputs:surface.connect = </Proto/Red/S.outputs:surface>
        def Shader "S"
        {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor = (1, 0, 0)
            token outputs:surface
        }
    }
}
def Xform "World"
{
    def "A" (instanceable = true
             references = </Proto>) {}
    def "B" (instanceable = true
             references = </Proto>) {}
}
""")
    assert main(["convert", str(usda), "-o", str(tmp_path / "back")]) == 0
    capsys.readouterr()
    mats = parse((tmp_path / "back" / "inst.mtl").read_bytes()).materials
    assert [m.name for m in mats] == ["Red"] and tuple(mats[0]["Kd"].rgb) == (1.0, 0.0, 0.0)


def test_array_and_wrong_typed_inputs_are_read_as_unset(tmp_path, capsys):
    """Hardening I7 / U11: an array-valued input (color3f[] of 20,000 colours) or a float where a
    colour belongs failed the whole file and printed the array; now one short warning, the rest read."""
    from mtlstudio.cli import main

    arr = ", ".join(["(1, 0, 0)"] * 20000)
    usda = tmp_path / "arr.usda"
    from helpers import preview_surface_usda

    usda.write_text(preview_surface_usda(f"color3f[] inputs:diffuseColor = [{arr}]", "float inputs:emissiveColor = 3",
                                         "float inputs:roughness = 0.25"))
    assert main(["convert", str(usda), "-o", str(tmp_path / "back")]) == 0
    err = capsys.readouterr().err
    assert "diffuseColor (color3f[]), emissiveColor (float)" in err and len(err) < 1000
    m = parse((tmp_path / "back" / "arr.mtl").read_bytes()).materials[0]
    # (no useSpecularWorkflow: the schema's metallic workflow, whose roughness is Pr, not an invented Ns)
    assert "Kd" not in m and "Ke" not in m and "Ns" not in m and m["Pr"] == pytest.approx(0.25)
    assert main(["render", str(usda), "--size", "16", "-o", str(tmp_path / "a.png")]) == 0
    assert "are not of UsdPreviewSurface's types" in capsys.readouterr().err


def test_a_texture_scale_of_the_wrong_shape_is_read_as_unset(tmp_path, capsys):
    """Hardening U11: a float2 inputs:scale on a UsdUVTexture is not a float4: read as no scale."""
    from helpers import preview_surface_usda
    from mtlstudio.cli import main

    (tmp_path / "t.png").write_bytes(_png())
    usda = tmp_path / "s.usda"
    text = preview_surface_usda("color3f inputs:diffuseColor.connect = </M/S/T.outputs:rgb>")
    text = text.replace('        token outputs:surface\n', '''        token outputs:surface
        def Shader "T"
        {
            uniform token info:id = "UsdUVTexture"
            asset inputs:file = @t.png@
            float2 inputs:scale = (0.5, 0.25)
            float3 outputs:rgb
        }
''', 1)
    usda.write_text(text)
    assert main(["convert", str(usda), "-o", str(tmp_path / "back")]) == 0
    capsys.readouterr()
    m = parse((tmp_path / "back" / "s.mtl").read_bytes()).materials[0]
    assert m.get("map_Kd") is not None and tuple(m["Kd"].rgb) == (1.0, 1.0, 1.0)  # (no scale: the map alone)
    assert main(["render", str(usda), "--size", "16", "--reference", "-o", str(tmp_path / "s.png")]) == 0


def test_two_packages_of_one_name_keep_their_own_textures(tmp_path):
    """Hardening T8 / T9: the textures of two usdz packages of one name taken out into one folder
    stay each package's own (both MTLs pointed at the first's), and a package changed since gets
    its new texture (the old one was kept)."""
    import zipfile

    from mtlstudio.usd.importer import unpacked

    out = tmp_path / "out"
    paths = []
    for sub, data in (("a", b"first"), ("b", b"second"), ("a", b"first")):
        (tmp_path / sub).mkdir(exist_ok=True)
        pkg = tmp_path / sub / "scene.usdz"
        with zipfile.ZipFile(pkg, "w", zipfile.ZIP_STORED) as z:
            z.writestr("scene.usda", "#usda 1.0\n")
            z.writestr("textures/t.png", data)
        paths.append(unpacked(f"{pkg}[textures/t.png]", str(out)))
    contents = [open(p, "rb").read() for p in paths]
    assert contents == [b"first", b"second", b"first"]
    assert paths[0] == paths[2] != paths[1]  # (the same bytes again: the same file)
