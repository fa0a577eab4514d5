"""Odd and extreme material files through every consumer: no exception, no NaN / Inf, valid USD.

Materials are drawn from every statement of the table with values and texture options that real
files get wrong (huge, tiny, negative, non-finite, wrong arity, missing and present textures), and
go through check, dump, the USD export (validated), USD -> MTL, and a render on the GPU and the
float64 reference.
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

from gl_helpers import gpu
from helpers import SAMPLES
from mtlstudio import parse
from mtlstudio.mtl.check import check_document
from mtlstudio.mtl.dump import document_to_json
from mtlstudio.preview import Camera, DEFAULT_AMBIENT, DEFAULT_LIGHTS, Scene, Settings, preview_material
from mtlstudio.geometry.meshes import sphere
from mtlstudio.preview.reference import ReferenceRenderer
from mtlstudio.preview.textures import TextureLoader
from mtlstudio.mtl.resolver import FileResolver
from mtlstudio.mtl.statements import STATEMENTS
from mtlstudio.usd.export import convert_document, validate
from mtlstudio.usd.importer import usd_to_mtl

TEXTURES = sorted(os.listdir(os.path.join(SAMPLES, "textures")))
VALUES = ["0", "1", "0.5", "-1", "2", "10", "3", "11", "1e30", "-1e30", "1e-30", "3.4e38", "1.7e308", "-3.4e38",
          "nan", "inf", "", "abc", "0 0 0", "1 1 1", "-0.5 2 3", "1e38 1e38 1e38", "1 2", "1 2 3 4",
          "spectral a.rfl 1", "xyz 1 1 1"]
OPTIONS = ["-s 2 2", "-s 0 0", "-s -1 1 1", "-s 1e30 1e30", "-s 1e-30 1e-30", "-o 0.5 0.5", "-o 1e30 0",
           "-bm 5", "-bm -1", "-bm 1e30", "-bm nan", "-clamp on", "-clamp off", "-mm 0 1", "-mm 1 -5",
           "-mm 1e30 1e30", "-imfchan r", "-imfchan m", "-imfchan z", "-blendu off", "-texres 64", "-cc on",
           "-boost 2", "-type sphere", "-s", "-bm"]
MAP_KEYS = {s.keyword for s in STATEMENTS if s.form == "map"}


@hs.composite
def statement(draw):
    key = draw(hs.sampled_from([s.keyword for s in STATEMENTS]))
    if key in MAP_KEYS:
        opts = draw(hs.lists(hs.sampled_from(OPTIONS), max_size=3))
        name = draw(hs.sampled_from(["textures/" + t for t in TEXTURES] + ["missing.png", "../outside.png", ""]))
        return " ".join([key, *opts, name]).rstrip()
    return f"{key} {draw(hs.sampled_from(VALUES))}".rstrip()


@hs.composite
def library(draw):
    lines = []
    for k in range(draw(hs.integers(1, 3))):
        lines.append("newmtl " + draw(hs.sampled_from(["a", "b c", "caf\u00e9", "1e30", f"m{k}", "a"])))
        lines += draw(hs.lists(statement(), max_size=10))
    return ("\n".join(lines) + "\n").encode("utf-8")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("robust")
    shutil.copytree(os.path.join(SAMPLES, "textures"), d / "textures")
    return d


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(library())
def test_usd_export_of_any_library_is_valid_and_reads_back(folder, data):
    path = folder / "lib.mtl"
    path.write_bytes(data)
    doc = parse(data)
    document_to_json(doc, check_document(doc))
    out = str(folder / "out" / "lib.usda")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    convert_document(doc, str(path), out)
    assert validate(out) == []
    back = str(folder / "out" / "back.mtl")
    usd_to_mtl(out, back)
    with open(back, "rb") as f:
        assert len(parse(f.read()).materials) == len(doc.materials)


def _scene():
    return Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(library())
def test_reference_render_of_any_material_is_finite(folder, data):
    loader = TextureLoader(FileResolver(str(folder)))
    for m in parse(data).materials:
        img = ReferenceRenderer().render(preview_material(m), _scene(), sphere(16, 8), Settings(size=12), loader)
        assert np.isfinite(img).all()


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(library())
def test_gpu_render_of_any_material_is_finite(folder, data):
    r = gpu()
    loader = TextureLoader(FileResolver(str(folder)))
    for m in parse(data).materials:
        img = r.render(preview_material(m), _scene(), sphere(24, 12), Settings(size=24), loader)
        assert np.isfinite(img).all(), m.display_name


def test_huge_values_are_clamped_with_notes():
    pm = preview_material(parse(b"newmtl m\nKs 3.4e38 1 1\nNs 1e30\nmap_Kd -bm 1e30 -s 1e30 1 x.png\n").material("m"))
    assert pm.Ks == (1e4, 1.0, 1.0) and pm.Ns == 1e5 and pm.maps["map_Kd"].scale == (1e4, 1.0)
    assert any("Ks" in n for n in pm.notes) and any("Ns" in n for n in pm.notes)


def test_metallic_with_a_roughness_map_and_ns_authors_roughness_once(folder):
    """Pm with map_Pr (no Pr) and Ns: the map gives the roughness; Ns is not authored over it."""
    path = folder / "pr.mtl"
    path.write_bytes(b"newmtl a\nPm 1\nNs 10\nmap_Pr textures/" + TEXTURES[0].encode() + b"\n")
    out = str(folder / "out" / "pr.usda")
    convert_document(parse(path.read_bytes()), str(path), out)
    assert validate(out) == []
    text = open(out, encoding="utf-8").read()
    assert text.count("inputs:roughness") == 1 and "roughnessTexture.outputs:r" in text


HUGE_OBJ = b"v 1e308 0 0\nv 1.5e308 1e308 0\nv 0 1 1e308\nvn 1e300 0 0\nf 1//1 2//1 3//1\n"


def test_a_model_with_huge_coordinates_renders_and_exports(tmp_path):
    from pxr import Usd, UsdGeom

    from mtlstudio.preview import Settings as S
    from mtlstudio.geometry.model import load_model
    from mtlstudio.usd.export import convert_obj

    path = tmp_path / "huge.obj"
    path.write_bytes(HUGE_OBJ)
    parts = load_model(str(path)).parts
    for _, mesh in parts:
        assert np.isfinite(mesh.positions).all() and np.abs(mesh.positions).max() <= 1.0 + 1e-9
        assert np.isfinite(mesh.interleaved()).all()
    img = gpu().render_parts([(preview_material(parse(b"newmtl m\n").material("m")), parts[0][1])],
                             Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((1.6, 1.1, 2.2))), S(size=32), None)
    assert np.isfinite(img).all() and (img[..., 3] > 0).any()  # drawn, not lost to overflow
    out = str(tmp_path / "huge.usda")
    report = convert_obj(str(path), out)
    assert any("beyond float32" in w for w in report.warnings) and validate(out) == []
    stage = Usd.Stage.Open(out)
    points = UsdGeom.Mesh(stage.GetPrimAtPath("/huge/Geom/mesh")).GetPointsAttr().Get()
    assert np.isfinite(np.array(points)).all()


def test_an_integer_of_5000_digits_is_a_diagnostic_not_an_internal_error(tmp_path, capsys):
    from mtlstudio.cli import main

    p = tmp_path / "big.mtl"
    p.write_text("newmtl a\nillum " + "1" * 5000 + "\nKd 1 0 0\n")
    for argv in (["check", str(p)], ["dump", str(p)], ["set", str(p), "a", "illum", "2" * 5000]):
        assert main(argv) == 1
        err = capsys.readouterr()
        assert "internal error" not in err.out + err.err and "digits" in err.out + err.err


def test_huge_coordinates_and_lights_give_warnings_not_numpy_noise(tmp_path):
    import subprocess
    import sys

    from helpers import STUDIO

    obj = tmp_path / "huge.obj"
    obj.write_text("v 1e308 0 0\nv -1e308 1e308 0\nv 0 -1e308 1e308\nf 1 2 3\n")
    for argv in (["convert", str(obj), "-o", str(tmp_path / "u"), "--jobs", "1"],
                 ["thumbs", str(obj), "-o", str(tmp_path / "t"), "--jobs", "1", "--size", "16"],
                 ["render", STUDIO, "--size", "16", "--light", "point:1e308,0,0", "-o", str(tmp_path / "x.png")],
                 ["render", STUDIO, "--size", "16", "--mesh", str(obj), "-o", str(tmp_path / "y.png")]):
        r = subprocess.run([sys.executable, "-m", "mtlstudio", *argv], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "RuntimeWarning" not in r.stderr and ".py:" not in r.stderr, r.stderr


BROKEN_IMAGES = {
    "bad.tga": b"\x00\x00\x02" + b"\x00" * 9 + b"\x10\x00\x10\x00\x18\x00" + b"\x01" * 20,
    "bad.exr": b"\x76\x2f\x31\x01" + b"\x02" * 60,
    "bad.hdr": b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\n" + b"\x02\x02" * 5,
}


@pytest.mark.parametrize("name", sorted(BROKEN_IMAGES))
@pytest.mark.parametrize("fmt", ["usda", "usdz"])
def test_a_broken_texture_is_one_warning_never_an_openimageio_pending_error(tmp_path, name, fmt):
    """OpenImageIO prints errors nobody retrieved when the process exits ("exited with a pending
    error message", "An ImageBuf was destroyed with a pending error"): every failure is taken and
    said once, naming the texture and the material, and the map is kept in customData."""
    import subprocess
    import sys

    (tmp_path / name).write_bytes(BROKEN_IMAGES[name])
    (tmp_path / "m.mtl").write_text(f"newmtl m\nKd 1 1 1\nmap_d {name}\nmap_Kd {name}\nmap_Ka {name}\n")
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "convert", str(tmp_path / "m.mtl"), "-o",
                        str(tmp_path / "out"), "--format", fmt], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "pending" not in r.stderr and "Traceback" not in r.stderr, r.stderr
    if name != "bad.hdr" or fmt == "usdz":  # (the HDR's header is whole: only its pixels are broken,
        # and only the usdz package, which converts it, reads them)
        assert f"map_d '{name}': cannot read the texture" in r.stderr


def test_a_stray_nul_byte_skips_its_line_not_the_file(tmp_path):
    """Issue 25 item 9: one NUL byte (a broken copy) makes its line an error, kept byte for byte;
    the rest of the library is read and editable.  A file that is mostly binary stays refused."""
    from mtlstudio.mtl.check import check_document
    from mtlstudio.mtl.document import parse

    data = b"newmtl a\nKd 1 0 0\nNs 1\x00 0\n\nnewmtl b\nKd 0 1 0\n"
    doc = parse(data)
    assert doc.binary_at is None and [m.name for m in doc.materials] == ["a", "b"]
    diags = check_document(doc)
    assert [(d.code, d.line, d.col) for d in diags] == [("nul-byte", 3, 5)]
    doc.material("b").set("Kd", (0.0, 0.0, 1.0))
    assert doc.write() == data.replace(b"Kd 0 1 0", b"Kd 0 0 1")  # (the NUL line as it was)
    png = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x10\x00\x00\x00\x10\x08\x02\x00\x00\x00"
    assert parse(png).binary_at is not None
