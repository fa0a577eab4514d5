"""MTL -> USD: layout, the mapping of every statement, validation, the CLI."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
from pxr import Sdf, Usd, UsdShade

from helpers import SAMPLES, STUDIO, corpus_params
from mtlstudio import parse
from mtlstudio.cli import main
from mtlstudio.usd.export import convert_document, ns_from_roughness, roughness_from_ns, validate

# the inputs UsdPreviewSurface defines (UsdPreviewSurface spec 2.5)
SPEC_INPUTS = {"diffuseColor", "emissiveColor", "useSpecularWorkflow", "specularColor", "metallic", "roughness",
               "clearcoat", "clearcoatRoughness", "opacity", "opacityMode", "opacityThreshold", "ior", "normal",
               "displacement", "occlusion"}


def convert(tmp_path, text: bytes, name="lib", textures=None, **kw):
    src = tmp_path / f"{name}.mtl"
    src.write_bytes(text)
    for t in textures or ():
        shutil.copyfile(os.path.join(SAMPLES, "textures", t), tmp_path / t)
    out = tmp_path / "out" / f"{name}.usda"
    out.parent.mkdir(exist_ok=True)
    report = convert_document(parse(text), str(src), str(out), **kw)
    assert validate(str(out)) == []
    return Usd.Stage.Open(str(out)), report


def surface(stage, mat):
    return UsdShade.Shader(stage.GetPrimAtPath(f"/lib/Materials/{mat}/PreviewSurface"))


def value(stage, mat, inp):
    return surface(stage, mat).GetInput(inp).Get()


def source(stage, mat, inp):
    src = surface(stage, mat).GetInput(inp).GetConnectedSources()[0]
    return UsdShade.Shader(src[0].source.GetPrim()), src[0].sourceName


@pytest.mark.parametrize("path", [STUDIO] + [p for p in corpus_params()])
def test_every_library_converts_and_validates(tmp_path, path):
    if path is None:
        pytest.skip("no corpus")
    out = tmp_path / "x.usda"
    convert_document(parse(open(path, "rb").read()), path, str(out))
    assert validate(str(out)) == []
    stage = Usd.Stage.Open(str(out))
    for prim in stage.Traverse():
        if prim.GetTypeName() == "Shader" and UsdShade.Shader(prim).GetIdAttr().Get() == "UsdPreviewSurface":
            assert {i.GetBaseName() for i in UsdShade.Shader(prim).GetInputs()} <= SPEC_INPUTS


def test_layout(tmp_path):
    stage, _ = convert(tmp_path, b"newmtl red paint\nKd 1 0 0\nnewmtl caf\xe9\nKd 0 1 0\n")
    root = stage.GetDefaultPrim()
    assert root.GetPath() == Sdf.Path("/lib") and root.GetTypeName() == "Xform"
    assert Usd.ModelAPI(root).GetKind() == "component"
    assert stage.GetMetadata("upAxis") == "Y" and stage.GetMetadata("metersPerUnit") == 1.0
    m = stage.GetPrimAtPath("/lib/Materials/red_paint")
    assert m.GetTypeName() == "Material" and m.GetDisplayName() == "red paint"
    assert stage.GetPrimAtPath("/lib/Materials/caf__").GetDisplayName() == "caf\u00e9"
    mat = UsdShade.Material(m)
    assert mat.GetSurfaceOutput().GetConnectedSources()[0][0].source.GetPath() == "/lib/Materials/red_paint/PreviewSurface"
    reader = UsdShade.Shader(stage.GetPrimAtPath("/lib/Materials/red_paint/stReader"))
    assert reader.GetIdAttr().Get() == "UsdPrimvarReader_float2"
    assert reader.GetInput("varname").Get() == "st" and reader.GetInput("varname").GetTypeName() == "string"


def test_colours_and_scalars(tmp_path):
    stage, _ = convert(tmp_path, b"newmtl m\nKd 0.5\nKs 0.2 0.3 0.4\nKe 1 0.5 0\nNs 64\nNi 1.5\nd 0.25\nPc 0.3\n"
                                 b"Pcr 0.2\nKa 0.1 0.1 0.1\nTf 1 0.9 0.8\nsharpness 200\nillum 2\nfoo bar\n")
    assert tuple(value(stage, "m", "diffuseColor")) == pytest.approx((0.5, 0.5, 0.5))
    r = (2 / 66) ** 0.25  # (Ns 64)
    assert tuple(value(stage, "m", "specularColor")) == pytest.approx(tuple(4.47 * k * r ** 5 for k in (0.2, 0.3, 0.4)),
                                                                      rel=1e-6)
    assert value(stage, "m", "useSpecularWorkflow") == 1
    assert tuple(value(stage, "m", "emissiveColor")) == pytest.approx((1, 0.5, 0))
    assert value(stage, "m", "roughness") == pytest.approx((2 / 66) ** 0.25, rel=1e-6)
    assert value(stage, "m", "ior") == pytest.approx(1.5) and value(stage, "m", "opacity") == pytest.approx(0.25)
    assert value(stage, "m", "clearcoat") == pytest.approx(0.3)
    assert value(stage, "m", "clearcoatRoughness") == pytest.approx(0.2)
    kept = stage.GetPrimAtPath("/lib/Materials/m").GetCustomData()["mtlstudio"]
    assert tuple(kept["Ka"]) == pytest.approx((0.1, 0.1, 0.1)) and kept["sharpness"] == 200
    assert list(kept["unknown"]) == ["foo bar"] and kept["illum"] == 2


@pytest.mark.parametrize("mtl, specular, expect", [
    (b"Ks 0.5 0.5 0.5\nNs 96\n", "fitted", 4.47 * 0.5 * (2 / 98) ** 1.25),  # Blender's usual material
    (b"Ks 0.5 0.5 0.5\nNs 96\n", "literal", 0.5),
    (b"Ks 1 1 1\nNs 1\n", "fitted", 1.0),  # (a very wide lobe: clamped to 1)
    (b"Ks 0.5 0.5 0.5\n", "fitted", 4.47 * 0.5 * 0.5 ** 5),  # no Ns: USD's roughness 0.5
])
def test_ks_to_specular_color(tmp_path, mtl, specular, expect):
    stage, _ = convert(tmp_path, b"newmtl m\n" + mtl, specular=specular)
    assert tuple(value(stage, "m", "specularColor")) == pytest.approx((expect,) * 3, rel=1e-6)


def test_blender_specular_is_f0_over_0_08(tmp_path):
    text = b"# Blender 4.2.0 MTL File: 'x.blend'\nnewmtl m\nKs 0.5 0.5 0.5\nNs 250\nillum 2\n"
    stage, _ = convert(tmp_path, text)
    assert tuple(value(stage, "m", "specularColor")) == pytest.approx((0.04,) * 3, rel=1e-6)
    (tmp_path / "b").mkdir()
    stage, _ = convert(tmp_path / "b", text, specular="literal")  # (a layer of its own: USD caches layers)
    assert tuple(value(stage, "m", "specularColor")) == pytest.approx((0.5,) * 3, rel=1e-6)


def test_a_ks_map_is_scaled_by_the_fitted_specular(tmp_path):
    stage, _ = convert(tmp_path, b"newmtl m\nKs 0.4 0.2 0.1\nNs 30\nmap_Ks checker_diffuse.png\n",
                       textures=["checker_diffuse.png"])
    tex = UsdShade.Shader(stage.GetPrimAtPath("/lib/Materials/m/specularTexture"))
    r = (2 / 32) ** 0.25
    assert tuple(tex.GetInput("scale").Get())[:3] == pytest.approx(tuple(4.47 * k * r ** 5 for k in (0.4, 0.2, 0.1)),
                                                                   rel=1e-6)


def test_tr_one_is_opaque(tmp_path):
    stage, _ = convert(tmp_path, b"newmtl m\nTr 1\nillum 2\n")
    assert value(stage, "m", "opacity") == 1.0


def test_metallic_workflow(tmp_path):
    stage, _ = convert(tmp_path, b"newmtl m\nKd 1 1 1\nKs 0.5 0.5 0.5\nNs 10\nPm 0.8\nPr 0.3\n")
    assert value(stage, "m", "useSpecularWorkflow") == 0
    assert value(stage, "m", "metallic") == pytest.approx(0.8) and value(stage, "m", "roughness") == pytest.approx(0.3)
    assert not surface(stage, "m").GetInput("specularColor")


def test_textures(tmp_path):
    text = (b"newmtl m\nKd 0.5 0.6 0.7\nmap_Kd -s 2 3 -o 0.1 0.2 -clamp on checker_diffuse.png\n"
            b"map_d -imfchan r disc_alpha.png\nnorm -bm 0.5 bumps_normal.png\nnewmtl maya\nKd 0 0 0\n"
            b"map_Kd checker_diffuse.png\nnewmtl h\nbump -bm 2 bumps_height.png\n"
            b"newmtl lost\nKd 0.3 0.3 0.3\nmap_Kd nowhere.png\n")
    stage, report = convert(tmp_path, text, textures=["checker_diffuse.png", "disc_alpha.png", "bumps_normal.png",
                                                      "bumps_height.png"])
    tex, out = source(stage, "m", "diffuseColor")
    assert tex.GetIdAttr().Get() == "UsdUVTexture" and out == "rgb"
    assert tex.GetInput("sourceColorSpace").Get() == "sRGB"
    assert tuple(tex.GetInput("scale").Get()) == pytest.approx((0.5, 0.6, 0.7, 1.0))
    assert tex.GetInput("wrapS").Get() == "clamp" and tex.GetInput("wrapT").Get() == "clamp"
    assert tex.GetInput("file").Get().path == "../checker_diffuse.png"
    xf = UsdShade.Shader(tex.GetInput("st").GetConnectedSources()[0][0].source.GetPrim())
    assert xf.GetIdAttr().Get() == "UsdTransform2d"
    assert tuple(xf.GetInput("scale").Get()) == (2, 3) and tuple(xf.GetInput("translation").Get()) == \
        pytest.approx((0.1, 0.2))
    op, out = source(stage, "m", "opacity")
    assert out == "r" and op.GetInput("sourceColorSpace").Get() == "raw"
    nrm, out = source(stage, "m", "normal")
    assert nrm.GetInput("sourceColorSpace").Get() == "raw"
    assert tuple(nrm.GetInput("scale").Get()) == (1, 1, 2, 1) and tuple(nrm.GetInput("bias").Get()) == \
        (-0.5, -0.5, -1, 0)
    maya, _ = source(stage, "maya", "diffuseColor")
    assert not maya.GetInput("scale") or tuple(maya.GetInput("scale").Get()) == (1, 1, 1, 1)
    assert any("Kd is 0 0 0 next to map_Kd" in w for w in report.warnings)
    baked, _ = source(stage, "h", "normal")
    assert baked.GetInput("file").Get().path.endswith("_normal.png")
    assert os.path.exists(tmp_path / "out" / os.path.basename(baked.GetInput("file").Get().path))
    assert tuple(value(stage, "lost", "diffuseColor")) == pytest.approx((0.3, 0.3, 0.3))
    assert stage.GetPrimAtPath("/lib/Materials/lost").GetCustomData()["mtlstudio"]["map_Kd_missing"] == "nowhere.png"
    assert any("nowhere.png" in w for w in report.warnings)


def test_displacement_and_baked_roughness(tmp_path):
    text = b"newmtl m\nNs 200\nmap_Ns stripes_specular.png\ndisp -mm 0.1 0.5 bumps_height.png\n"
    stage, _ = convert(tmp_path, text, textures=["stripes_specular.png", "bumps_height.png"])
    d, out = source(stage, "m", "displacement")
    assert out == "r" and tuple(d.GetInput("scale").Get())[:3] == pytest.approx((0.5,) * 3)
    assert tuple(d.GetInput("bias").Get())[:3] == pytest.approx((0.1,) * 3)
    r, _ = source(stage, "m", "roughness")
    assert r.GetInput("file").Get().path.endswith("_roughness.png")


@pytest.mark.parametrize("mode", ["beckmann", "blender", "adobe"])
@pytest.mark.parametrize("ns", [0.0, 1.0, 10.0, 96.0, 500.0, 1000.0])
def test_roughness_round_trip(mode, ns):
    ks = (0.5, 0.4, 0.3)
    r = roughness_from_ns(ns, mode, ks)
    assert 0.0 <= r <= 1.0
    if mode == "blender" and ns >= 1000:
        return
    assert ns_from_roughness(r, mode, ks) == pytest.approx(ns, abs=1e-4, rel=1e-6)


def test_roughness_modes(tmp_path):
    text = b"newmtl m\nKs 0.5 0.5 0.5\nNs 100\n"
    for mode, expected in (("beckmann", (2 / 102) ** 0.25), ("blender", 1 - (0.1) ** 0.5),
                           ("adobe", (2 / (100 * 0.5 + 2)) ** 0.5)):
        stage, _ = convert(tmp_path, text, name=mode, roughness=mode)
        assert UsdShade.Shader(stage.GetPrimAtPath(f"/{mode}/Materials/m/PreviewSurface")).GetInput(
            "roughness").Get() == pytest.approx(expected, rel=1e-6)


# -- the CLI ---------------------------------------------------------------------------------
def test_convert_cli(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1"]) == 0
    assert (out / "studio.usda").exists()
    assert main(["check", str(out / "studio.usda")]) == 0
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1"]) == 1  # exists
    assert "use --force" in capsys.readouterr().err
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1", "--force", "--format", "usdc"]) == 0
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1", "--format", "usdz"]) == 0
    import zipfile

    names = zipfile.ZipFile(out / "studio.usdz").namelist()
    assert names[0].endswith(".usdc") and any(n.endswith("checker_diffuse.png") for n in names)


def test_a_usdz_is_the_same_bytes_from_run_to_run(tmp_path):
    """Every member is stamped 1980-01-01 00:00 (the zip writer stamps the time of day), its CRC and
    its 64-byte alignment untouched: two runs a clock tick apart write the same package."""
    import time
    import zipfile

    from mtlstudio.usd import package

    scene = os.path.join(os.path.dirname(STUDIO), "studio_scene.obj")
    outs = []
    for i in range(2):
        out = tmp_path / f"run{i}"
        assert main(["convert", scene, "-o", str(out), "--jobs", "1", "--format", "usdz"]) == 0
        outs.append((out / "studio_scene.usdz").read_bytes())
        if not i:
            time.sleep(2.1)  # (the zip clock counts in 2 s)
    assert outs[0] == outs[1]
    with zipfile.ZipFile(tmp_path / "run0" / "studio_scene.usdz") as z:
        assert z.testzip() is None
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}
        assert all((i.header_offset + 30 + len(i.filename) + len(i.extra)) % 64 == 0 for i in z.infolist())
    assert (package.ZIP_DATE, package.ZIP_TIME) == (0x0021, 0)


def test_convert_batch_goes_on_past_bad_inputs(tmp_path, capsys):
    bad = tmp_path / "bad.mtl"
    bad.write_bytes(b"newmtl a\nKd 1 1\n")
    assert main(["convert", str(bad), STUDIO, "-o", str(tmp_path / "o"), "--jobs", "2"]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:2:4: error: Kd expects 1 or 3 numbers, got 2 [arity]" in err
    # the bad library is still written from what it says readably (material a, without the bad Kd)
    assert (tmp_path / "o" / "studio.usda").exists() and (tmp_path / "o" / "bad.usda").exists()


def test_check_reports_invalid_usd(tmp_path, capsys):
    broken = tmp_path / "b.usda"
    broken.write_text("#usda 1.0\ndef Material \"m\" {\n}\n")
    code = main(["check", str(broken)])
    out = capsys.readouterr().out
    assert code == 1 and "Traceback" not in out
    assert f"{broken}:1:1: error: " in out and "defaultPrim" in out and "[usd-validation]" in out
    junk = tmp_path / "j.usda"
    junk.write_text("not usd at all")
    assert main(["check", str(junk)]) == 1


def test_obj_geometry(tmp_path):
    from pxr import UsdGeom

    from mtlstudio.usd.export import convert_obj

    out = tmp_path / "scene.usda"
    convert_obj(os.path.join(SAMPLES, "studio_scene.obj"), str(out))
    assert validate(str(out)) == []
    stage = Usd.Stage.Open(str(out))
    meshes = [p for p in stage.Traverse() if p.GetTypeName() == "Mesh"]
    assert [m.GetName() for m in meshes] == ["plinth", "crate", "pyramid"]
    crate = UsdGeom.Mesh(meshes[1])
    assert list(crate.GetFaceVertexCountsAttr().Get()) == [4] * 6  # the file's quads, kept
    assert len(crate.GetPointsAttr().Get()) == 8  # its corners shared, as in the file
    st = UsdGeom.PrimvarsAPI(crate).GetPrimvar("st")
    assert st and st.GetInterpolation() == "faceVarying" and list(st.GetIndices()) == [0, 1, 2, 3] * 6
    assert crate.GetNormalsInterpolation() == "uniform" and len(crate.GetNormalsAttr().Get()) == 6  # (its vn)
    bound = UsdShade.MaterialBindingAPI(crate.GetPrim()).GetDirectBinding().GetMaterialPath()
    assert bound == "/scene/Materials/checker_wood"
    assert stage.GetPrimAtPath("/scene/Materials/matte_clay")  # every material of the mtllib


def test_obj_geometry_with_subsets(tmp_path):
    from pxr import UsdGeom

    from mtlstudio.usd.export import convert_obj

    (tmp_path / "two.mtl").write_bytes(b"newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    (tmp_path / "two.obj").write_bytes(b"mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\n"
                                       b"usemtl blue\nf 2 4 3\nusemtl nothere\nf 1 3 4\n")
    out = tmp_path / "two.usda"
    report = convert_obj(str(tmp_path / "two.obj"), str(out))
    assert validate(str(out)) == []
    stage = Usd.Stage.Open(str(out))
    _same_triangles(str(out), str(tmp_path / "two.obj"))
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/two/Geom/mesh"))
    subsets = UsdGeom.Subset.GetGeomSubsets(mesh, "face", "materialBind")
    assert sorted(s.GetPrim().GetName() for s in subsets) == ["blue", "nothere", "red"]
    red = next(s for s in subsets if s.GetPrim().GetName() == "red")
    assert list(red.GetIndicesAttr().Get()) == [0]
    assert UsdShade.MaterialBindingAPI(red.GetPrim()).GetDirectBinding().GetMaterialPath() == "/two/Materials/red"
    assert any("nothere" in w for w in report.warnings)


def test_convert_cli_obj(tmp_path, capsys):
    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "-o", str(tmp_path), "--jobs", "1",
                 "--format", "usdz"]) == 0
    assert (tmp_path / "studio_scene.usdz").exists()
    broken = tmp_path / "broken.obj"
    broken.write_bytes(b"v 0 0 0\nf 1 2 3\n")
    assert main(["convert", str(broken), "-o", str(tmp_path / "o"), "--jobs", "1"]) == 1
    assert f"{broken}:2:3: error:" in capsys.readouterr().err


@pytest.mark.parametrize("path", corpus_params("**/*.obj"))
def test_corpus_objs_convert_and_validate(tmp_path, path):
    from mtlstudio.usd.export import convert_obj

    out = tmp_path / "x.usdc"
    convert_obj(path, str(out))
    assert validate(str(out)) == []
    _same_triangles(str(out), path)


def _same_triangles(usd_path, obj_path):
    """The USD meshes' polygons, fanned into triangles, are the OBJ's triangles (positions, in order
    within each part): nothing lost or moved by keeping polygons and shared points."""
    import numpy as np
    from pxr import UsdGeom

    from mtlstudio.geometry.obj import parse_obj

    with open(obj_path, "rb") as f:
        model = parse_obj(f.read())
    want = sorted(map(tuple, np.vstack([p.positions.reshape(-1, 9) for p in model.parts]).astype(np.float32)
                      .tolist()))
    got = []
    stage = Usd.Stage.Open(usd_path)
    for prim in stage.Traverse():
        if prim.GetTypeName() != "Mesh":
            continue
        mesh = UsdGeom.Mesh(prim)
        pts = np.array(mesh.GetPointsAttr().Get(), np.float32)
        idx = np.array(mesh.GetFaceVertexIndicesAttr().Get())
        at = 0
        for n in mesh.GetFaceVertexCountsAttr().Get():
            face = idx[at:at + n]
            at += n
            for k in range(1, n - 1):
                got.append(tuple(pts[[face[0], face[k], face[k + 1]]].reshape(-1).tolist()))
    assert sorted(got) == want


def test_mtl_usd_mtl_round_trip(tmp_path):
    from mtlstudio.usd.importer import usd_to_mtl

    src = tmp_path / "lib.mtl"
    textures = ["checker_diffuse.png", "stripes_specular.png", "bumps_normal.png", "disc_alpha.png"]
    for t in textures:
        shutil.copyfile(os.path.join(SAMPLES, "textures", t), tmp_path / t)
    text = (b"newmtl a\nKa 0.1 0.1 0.1\nKd 0.5 0.25 0.125\nKs 0.3 0.3 0.3\nKe 0.1 0 0\nNs 96\nNi 1.45\nd 0.75\n"
            b"illum 2\nTf 1 0.9 0.8\nmystery 1 2 3\nmap_Kd -s 2 3 -o 0.25 0.5 checker_diffuse.png\n"
            b"map_Ks stripes_specular.png\nnorm -bm 0.5 bumps_normal.png\nmap_d -imfchan r disc_alpha.png\n"
            b"newmtl b\nKd 1 0 0\nNs 7.5\n")
    src.write_bytes(text)
    for mode in ("beckmann", "blender", "adobe"):
        usd = tmp_path / f"{mode}.usda"
        convert_document(parse(text), str(src), str(usd), roughness=mode)
        back = tmp_path / f"{mode}.mtl"
        usd_to_mtl(str(usd), str(back), roughness=mode)
        a, b = parse(text), parse(back.read_bytes())
        for name in ("a", "b"):
            ma, mb = a.material(name), b.material(name)
            for key in ("Kd", "Ks", "Ke", "Ka", "Tf"):
                if ma.get(key) is not None:
                    assert mb[key].rgb == pytest.approx(ma[key].rgb, abs=1e-6), (mode, name, key)
            assert mb["Ns"] == pytest.approx(ma["Ns"], abs=1e-4), (mode, name)
            for key in ("Ni", "d", "illum"):
                if ma.get(key) is not None:
                    assert mb.get(key) == ma.get(key) or mb[key] == pytest.approx(ma[key])
        for key in ("map_Kd", "map_Ks", "norm", "map_d"):
            ta, tb = a.material("a")[key], b.material("a")[key]
            assert os.path.basename(tb.path) == ta.path
            assert tb.option("s")[:2] == pytest.approx(ta.option("s")[:2])
            assert tb.option("o")[:2] == pytest.approx(ta.option("o")[:2])
        assert b.material("a")["norm"].option("bm") == pytest.approx(0.5)
        assert [ln.keyword for ln in b.material("a").unknown_statements()] == ["mystery"]


def test_convert_cli_usd_to_mtl(tmp_path):
    out = tmp_path / "o"
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1"]) == 0
    assert main(["convert", str(out / "studio.usda"), "-o", str(tmp_path / "back"), "--jobs", "1"]) == 0
    back = tmp_path / "back" / "studio.mtl"
    assert main(["check", str(back)]) == 0
    assert [m.name for m in parse(back.read_bytes()).materials] == [m.name for m in parse(open(STUDIO, "rb").read())
                                                                     .materials]


def test_usdz_converts_other_texture_formats_to_png(tmp_path):
    import zipfile

    import OpenImageIO as oiio

    buf = oiio.ImageBuf(os.path.join(SAMPLES, "textures", "checker_diffuse.png"))
    buf.write(str(tmp_path / "wood.tga"))
    (tmp_path / "t.mtl").write_bytes(b"newmtl m\nKd 1 1 1\nmap_Kd wood.tga\n")
    assert main(["convert", str(tmp_path / "t.mtl"), "-o", str(tmp_path / "o"), "--format", "usdz",
                 "--jobs", "1"]) == 0
    names = zipfile.ZipFile(tmp_path / "o" / "t.usdz").namelist()
    assert any(n.endswith("wood.png") for n in names) and not any(n.endswith(".tga") for n in names)
    assert main(["check", str(tmp_path / "o" / "t.usdz")]) == 0


def test_outside_textures_are_not_packed(tmp_path):
    import zipfile

    (tmp_path / "lib").mkdir()
    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "outside.png")
    (tmp_path / "lib" / "t.mtl").write_bytes(b"newmtl m\nKd 1 1 1\nmap_Kd ../outside.png\n")
    assert main(["convert", str(tmp_path / "lib" / "t.mtl"), "-o", str(tmp_path / "o"), "--format", "usdz",
                 "--jobs", "1"]) == 0
    assert not any(n.endswith(".png") for n in zipfile.ZipFile(tmp_path / "o" / "t.usdz").namelist())
    assert main(["convert", str(tmp_path / "lib" / "t.mtl"), "-o", str(tmp_path / "o2"), "--format", "usdz",
                 "--jobs", "1", "--allow-outside"]) == 0
    assert any(n.endswith("outside.png") for n in zipfile.ZipFile(tmp_path / "o2" / "t.usdz").namelist())


def test_obj_textures_resolve_against_their_library_folder(tmp_path):
    from mtlstudio.usd.export import convert_obj
    from helpers import model_with_library_elsewhere

    obj = model_with_library_elsewhere(tmp_path)
    out = tmp_path / "out" / "m.usda"
    out.parent.mkdir()
    report = convert_obj(str(obj), str(out), allow_outside=True)
    assert not [w for w in report.warnings if ".png" in w], report.warnings
    assert validate(str(out)) == []
    text = out.read_text(encoding="utf-8")
    assert "@../mats/tex/c.png@" in text and "@../mats2/tex/d.png@" in text


def test_kept_maps_keep_their_options_and_a_path_that_still_resolves(tmp_path):
    """map_Ka / refl / decal / map_Ps live in customData: written as they were, and on the way back
    their file names are made relative to the new MTL's folder, as the connected maps' are."""
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.usd.importer import usd_to_mtl

    (tmp_path / "lib" / "tex").mkdir(parents=True)
    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "lib" / "tex" / "c.png")
    src = tmp_path / "lib" / "a.mtl"
    src.write_bytes(b"newmtl a\nKd 1 1 1\nmap_Ka -s 2 2 tex/c.png\nrefl -type sphere tex/c.png\n"
                    b"decal nowhere.png\n")
    out = tmp_path / "usd" / "a.usda"
    out.parent.mkdir()
    convert_document(parse(src.read_bytes()), str(src), str(out))
    assert validate(str(out)) == []
    back = tmp_path / "back" / "deeper" / "a.mtl"
    back.parent.mkdir(parents=True)
    usd_to_mtl(str(out), str(back))
    m = parse(back.read_bytes()).materials[0]
    assert m.get("map_Ka").option("s")[:2] == (2.0, 2.0) and m.get("refl").options.get("type") == "sphere"
    res = FileResolver(str(back.parent), allow_outside=True)
    for key in ("map_Ka", "refl"):
        assert res.resolve(m.get(key).path).found, m.get(key).path
    assert m.get("decal").path == "nowhere.png"  # a missing file: as written


def test_usdz_holds_its_textures_under_their_names_and_comes_back_with_them(tmp_path):
    """The package: the layer first, then textures/<name> as the layer names them, with no USD
    warning on the way; back to MTL, its textures are copied out beside the new library."""
    import subprocess
    import sys
    import zipfile

    from mtlstudio.mtl.resolver import FileResolver

    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "convert", STUDIO, "-o", str(out), "--format", "usdz",
                        "--jobs", "1"], capture_output=True, text=True)
    assert r.returncode == 0 and "Warning" not in r.stderr, r.stderr
    names = zipfile.ZipFile(out / "studio.usdz").namelist()
    assert names[0] == "studio.usdc" and "textures/checker_diffuse.png" in names
    assert not any(n.split("/")[0].isdigit() for n in names)
    assert main(["check", str(out / "studio.usdz")]) == 0
    back = tmp_path / "back"
    assert main(["convert", str(out / "studio.usdz"), "-o", str(back), "--jobs", "1"]) == 0
    doc = parse((back / "studio.mtl").read_bytes())
    res = FileResolver(str(back))
    paths = [m.get(k).path for m in doc.materials for k in ("map_Kd", "map_Ks", "map_Ke", "map_d", "norm")
             if m.get(k) is not None]
    assert paths and all(res.resolve(p).found for p in paths), paths
    assert all(p.startswith("studio_textures/") for p in paths)


def test_spectral_and_xyz_colours_kept_in_custom_data_come_back_as_written(tmp_path):
    from mtlstudio.usd.importer import usd_to_mtl

    src = tmp_path / "s.mtl"
    src.write_bytes(b"newmtl a\nKa spectral ka.rfl 0.5\nTf xyz 0.9 1 0.8\nKd 0.5 0.5 0.5\n")
    out = tmp_path / "s.usda"
    convert_document(parse(src.read_bytes()), str(src), str(out))
    assert validate(str(out)) == []
    back = tmp_path / "back.mtl"
    usd_to_mtl(str(out), str(back))
    m = parse(back.read_bytes()).materials[0]
    texts = {ln.key: ln.text for ln in m.lines if ln.key}
    assert texts["Ka"] == "spectral ka.rfl 0.5" and texts["Tf"] == "xyz 0.9 1 0.8"


def test_usdz_textures_of_the_same_name_in_two_folders_both_go_in(tmp_path):
    import zipfile

    for folder, tex in (("a", "checker_diffuse.png"), ("b", "stripes_specular.png")):
        (tmp_path / folder).mkdir()
        shutil.copyfile(os.path.join(SAMPLES, "textures", tex), tmp_path / folder / "wood.png")
    (tmp_path / "c.mtl").write_bytes(b"newmtl m\nKs 1 1 1\nmap_Kd a/wood.png\nmap_Ks b/wood.png\n")
    assert main(["convert", str(tmp_path / "c.mtl"), "-o", str(tmp_path / "o"), "--format", "usdz",
                 "--jobs", "1"]) == 0
    z = zipfile.ZipFile(tmp_path / "o" / "c.usdz")
    assert sorted(z.namelist()[1:]) == ["textures/wood-2.png", "textures/wood.png"]
    assert z.read("textures/wood.png") != z.read("textures/wood-2.png")


@pytest.mark.parametrize("fmt", ["usda", "usdc"])
def test_textures_copy_makes_an_output_folder_that_moves(tmp_path, fmt):
    from pxr import UsdUtils

    from mtlstudio.cli import main

    shutil.copytree(SAMPLES, tmp_path / "samples", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    out = tmp_path / "out"
    assert main(["convert", str(tmp_path / "samples" / "studio.mtl"), str(tmp_path / "samples" / "studio_scene.obj"),
                 "-o", str(out), "--format", fmt, "--textures", "copy", "--jobs", "1"]) == 0
    copied = sorted(os.listdir(out / "studio_textures"))
    assert "checker_diffuse.png" in copied and "bumps_normal.png" in copied
    moved = tmp_path / "elsewhere"
    shutil.move(str(out), moved)
    shutil.rmtree(tmp_path / "samples")  # nothing may point back at the inputs
    for layer in (f"studio.{fmt}", f"studio_scene.{fmt}"):
        _, assets, unresolved = UsdUtils.ComputeAllDependencies(str(moved / layer))
        assert not unresolved and assets and all(str(moved) in a for a in assets), (layer, assets, unresolved)
        assert validate(str(moved / layer)) == []


def test_textures_reference_names_them_where_they_lie(tmp_path):
    from mtlstudio.cli import main

    out = tmp_path / "out"
    assert main(["convert", os.path.join(SAMPLES, "studio.mtl"), "-o", str(out), "--jobs", "1"]) == 0
    assert not (out / "studio_textures").exists()
    assert "textures/checker_diffuse.png@" in (out / "studio.usda").read_text()


def test_a_baked_texture_is_not_overwritten_without_force(tmp_path, capsys):
    from mtlstudio.cli import main

    out = tmp_path / "out"
    out.mkdir()
    baked = out / "studio_bumpy_stone_normal.png"
    baked.write_bytes(b"mine")
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1"]) == 1
    assert baked.read_bytes() == b"mine" and "use --force" in capsys.readouterr().err
    assert main(["convert", STUDIO, "-o", str(out), "--jobs", "1", "--force"]) == 0
    assert baked.read_bytes() != b"mine"


def test_an_unreadable_map_ns_is_a_warning_and_the_library_converts(tmp_path, capsys):
    from mtlstudio.cli import main

    (tmp_path / "ns.png").write_text("not a PNG at all")
    (tmp_path / "ns.mtl").write_bytes(b"newmtl m\nKd 0.5 0.5 0.5\nKs 1 1 1\nNs 100\nmap_Ns ns.png\n")
    assert main(["convert", str(tmp_path / "ns.mtl"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    assert "material 'm': map_Ns 'ns.png': cannot read the texture" in err
    assert (tmp_path / "out" / "ns.usda").is_file()


def test_usdz_textures_come_out_whole_even_deflated(tmp_path):
    import zipfile

    from mtlstudio.usd.importer import usd_to_mtl

    from mtlstudio.cli import main

    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "-o", str(tmp_path), "--format", "usdz",
                 "--jobs", "1"]) == 0
    src = tmp_path / "studio_scene.usdz"
    deflated = tmp_path / "deflated.usdz"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(deflated, "w") as zout:
        for info in zin.infolist():  # the layer stays stored (USD maps it); the textures are deflated
            kind = zipfile.ZIP_STORED if info.filename.endswith(".usdc") else zipfile.ZIP_DEFLATED
            zout.writestr(info.filename, zin.read(info), compress_type=kind)
    usd_to_mtl(str(deflated), str(tmp_path / "back" / "x.mtl"))
    out = tmp_path / "back" / "deflated_textures" / "textures" / "checker_diffuse.png"
    with open(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), "rb") as f:
        assert out.read_bytes() == f.read()


def test_illum_0_and_1_without_ks_have_no_highlight_in_usd_and_no_ks_back(tmp_path):
    from pxr import Usd, UsdShade

    from mtlstudio.usd.importer import usd_to_mtl

    src = tmp_path / "m.mtl"
    src.write_bytes(b"newmtl flat\nKd 0.5 0.5 0.5\nillum 1\nnewmtl shiny\nKd 0.5 0.5 0.5\nillum 2\n")
    out = tmp_path / "m.usda"
    convert_document(parse(src.read_bytes()), str(src), str(out))
    stage = Usd.Stage.Open(str(out))
    flat = UsdShade.Shader(stage.GetPrimAtPath("/m/Materials/flat/PreviewSurface"))
    assert tuple(flat.GetInput("specularColor").Get()) == (0, 0, 0)
    assert flat.GetInput("useSpecularWorkflow").Get() == 1
    shiny = UsdShade.Shader(stage.GetPrimAtPath("/m/Materials/shiny/PreviewSurface"))
    assert not shiny.GetInput("specularColor")  # illum 2 keeps UsdPreviewSurface's own default
    usd_to_mtl(str(out), str(tmp_path / "back.mtl"))
    back = parse((tmp_path / "back.mtl").read_bytes())
    assert back.material("flat").get("Ks") is None and back.material("flat").get("illum") == 1


def test_a_nameless_blender_material_converts_renders_and_binds(tmp_path):
    from pxr import Usd, UsdShade

    from mtlstudio.cli import main

    (tmp_path / "b.mtl").write_bytes(b"# Blender MTL File\nnewmtl \nKd 0.8 0.1 0.1\nillum 2\n")
    (tmp_path / "b.obj").write_bytes(b"mtllib b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \nf 1 2 3\n")
    assert main(["check", str(tmp_path / "b.mtl")]) == 0
    assert main(["convert", str(tmp_path / "b.obj"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 0
    stage = Usd.Stage.Open(str(tmp_path / "out" / "b.usda"))
    mesh = next(p for p in stage.Traverse() if p.GetTypeName() == "Mesh")
    bound = UsdShade.MaterialBindingAPI(mesh).ComputeBoundMaterial()[0]
    assert bound and tuple(UsdShade.Shader(bound.GetPrim().GetChild("PreviewSurface")).GetInput(
        "diffuseColor").Get()) == pytest.approx((0.8, 0.1, 0.1))
    assert main(["render", str(tmp_path / "b.mtl"), "--size", "16", "--reference", "-o",
                 str(tmp_path / "x.png")]) == 0


def _rgb_png(path, px):
    from mtlstudio.images import write_png8

    write_png8(str(path), np.ascontiguousarray(px, np.uint8))


@pytest.mark.parametrize("kind", ["grey", "normal", "colour"])
def test_a_bump_map_is_a_height_map_unless_it_really_is_a_normal_map(tmp_path, capsys, kind):
    from mtlstudio.cli import main

    y, x = np.mgrid[0:32, 0:32]
    if kind == "grey":  # a height map saved as RGB, R = G = B
        px = np.repeat(((np.sin(x / 3.0) + 1) * 120)[..., None], 3, axis=2)
    elif kind == "normal":  # blue-dominant, red and green around 0.5
        px = np.stack([128 + 20 * np.sin(x / 3.0), 128 + 20 * np.cos(y / 3.0), np.full(x.shape, 240)], axis=-1)
    else:
        px = np.stack([x * 8, y * 8, np.full(x.shape, 60)], axis=-1)
    _rgb_png(tmp_path / "b.png", px)
    (tmp_path / "m.mtl").write_bytes(b"newmtl m\nKd 0.5 0.5 0.5\nbump -bm 0.5 b.png\n")
    assert main(["convert", str(tmp_path / "m.mtl"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    text = (tmp_path / "out" / "m.usda").read_text()
    baked = (tmp_path / "out" / "m_m_normal.png").exists()
    if kind == "normal":
        assert not baked and "@../b.png@" in text and "used as a tangent-space normal map" in err
    else:
        assert baked and "m_m_normal.png" in text
        assert ("luminance is used as the height" in err) == (kind == "colour")


def test_convert_validates_the_layer_it_wrote_in_memory(tmp_path, monkeypatch, capsys):
    """convert checks the layer as saved (under the temporary name, in memory, not read back): the
    same answer as the validators on the file, and a problem names the output, not the temporary."""
    from mtlstudio.usd import export

    out = tmp_path / "studio.usda"
    report = export.convert_document(parse(open(STUDIO, "rb").read()), STUDIO, str(out), check=True)
    assert report.problems == [] == validate(str(out), ours=True)
    scene = tmp_path / "scene.usdc"
    assert export.convert_obj(os.path.join(SAMPLES, "studio_scene.obj"), str(scene), check=True).problems == [] \
        == validate(str(scene), ours=True)
    begin = export.begin

    def no_metadata(*a, **k):  # a layer without upAxis: StageMetadataChecker's error
        draft, *rest = begin(*a, **k)
        del draft.metadata["upAxis"]
        return (draft, *rest)

    monkeypatch.setattr(export, "begin", no_metadata)
    report = export.convert_document(parse(open(STUDIO, "rb").read()), STUDIO, str(out), check=True)
    assert report.problems == validate(str(out), ours=True) and any("upAxis" in p for p in report.problems)
    assert main(["convert", STUDIO, "-o", str(tmp_path / "cli")]) == 1
    err = capsys.readouterr().err
    assert f"{tmp_path / 'cli' / 'studio.usda'}: error: " in err and "upAxis" in err and "[usd-validation]" in err
    assert ".studio.usda." not in err  # (the temporary file's name)


def test_the_customdata_note_is_one_short_line_however_many_materials(tmp_path, capsys):
    lib = tmp_path / "cad.mtl"
    lib.write_bytes(b"".join(b"newmtl App%d\nKa 0.2 0.2 0.2\nKd 0.5 0.5 0.5\nillum 2\n" % k for k in range(207)) +
                    b"newmtl glass\nTf 0.5 0.5 0.5\n")
    assert main(["convert", str(lib), "-o", str(tmp_path / "o")]) == 0
    (note,) = [ln for ln in capsys.readouterr().err.splitlines() if ": note: " in ln]
    assert note == (f"{lib}: note: kept in customData (UsdPreviewSurface has no input for them): Ka (207 materials, "
                    "first: App0); illum (207 materials, first: App0); Tf (glass)")


def test_a_warning_of_the_usd_look_names_its_material_once(tmp_path, capsys):
    lib = tmp_path / "f.mtl"
    lib.write_bytes(b"newmtl Floor\nKd 0.5 0.5 0.5\nmap_Kd gone.png\n")
    assert main(["render", str(lib), "-o", str(tmp_path / "x.png"), "--size", "8", "--model", "usdpreviewsurface"]) == 0
    err = capsys.readouterr().err
    assert f"{lib}: warning: material 'Floor': map_Kd 'gone.png': missing" in err
    assert "material 'Floor': material 'Floor'" not in err


def test_many_names_that_map_to_one_identifier_take_linear_work():
    """Hardening I6: 16,000 names that all become x___ looked through x____2 ... x____k each
    (quadratic: 74 s); the numbering now goes on where it got to."""
    from mtlstudio.usd.mapping import UsedNames, identifier

    class Counting(UsedNames):
        looks = 0

        def __contains__(self, item):
            Counting.looks += 1
            return super().__contains__(item)

    used = Counting()
    names = [identifier("x" + "!$%&"[i % 4] * 3, used) for i in range(2000)]
    assert len(set(names)) == 2000 and names[:3] == ["x___", "x____2", "x____3"]
    assert Counting.looks <= 3 * 2000


def test_illum_0_is_written_unlit_and_comes_back(tmp_path):
    """illum 0 (colour only): Kd becomes emissiveColor over a black diffuseColor, so every USD
    viewer shows the colour unlit as the MTL means it; Ke (which illum 0 does not show) is kept;
    USD -> MTL gives Kd, Ke and illum 0 back as written."""
    from mtlstudio.cli import main

    text = b"newmtl u\nKd 1 0 1\nKe 0.5 0.5 0\nillum 0\n"
    stage, _ = convert(tmp_path, text)
    assert tuple(value(stage, "u", "diffuseColor")) == (0.0, 0.0, 0.0)
    assert tuple(value(stage, "u", "emissiveColor")) == (1.0, 0.0, 1.0)
    assert main(["convert", str(tmp_path / "out" / "lib.usda"), "-o", str(tmp_path / "back")]) == 0
    back = (tmp_path / "back" / "lib.mtl").read_bytes()
    assert back.endswith(text), back


def test_illum_0_looks_the_same_in_both_models(tmp_path):
    import numpy as np

    import mtlstudio
    from gl_helpers import gpu
    from mtlstudio.preview.appearance import image_delta_e

    gpu()
    lib = os.path.join(SAMPLES, "studio.mtl")
    kw = dict(size=48, env="none", ambient=(0.0, 0.0, 0.0))
    bp = mtlstudio.render(lib, "unlit_marker", **kw)
    usd = mtlstudio.render(lib, "unlit_marker", model="usdpreviewsurface", **kw)
    assert image_delta_e(bp, usd) < 0.5 and np.isfinite(usd).all()
