"""Maps as Blender means them: ``--convention spec|blender|auto``.

Blender's OBJ exporter writes its roughness texture as ``map_Ns`` and its metallic texture as
``refl`` (``-imfchan`` naming the channel of a packed glTF-style image), and Ns = 1000 (1 - r)^2.
Read by the specification, ``map_Ns`` multiplies Ns, and baking it gives an inverted roughness."""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np
import pytest

from mtlstudio.batch.convert import Task, convert_one
from mtlstudio.mtl.document import parse
from mtlstudio.mtl.semantics import convention, written_by_blender
from mtlstudio.preview.material import preview_material
from mtlstudio.preview.textures import remapped
from mtlstudio.images import TextureImage


def _png(path, w, h, f):
    raw = b"".join(b"\0" + b"".join(bytes(f(x, y)) for x in range(w)) for y in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))

    with open(path, "wb") as out:
        out.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                  + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


HEADER = b"# Blender 4.2.0 MTL File: 'scene.blend'\n# www.blender.org\n\n"
BODY = (b"newmtl Metal\nNs 250.000000\nKa 1.000000 1.000000 1.000000\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\n"
        b"Ni 1.45\nd 1.0\nillum 3\nmap_Ns -imfchan g orm.png\nrefl -imfchan b orm.png\n\n"
        b"newmtl Plain\nNs 360.000000\nKd 0.8 0.2 0.2\nKs 0.5 0.5 0.5\nillum 2\nmap_Ns rough.png\n\n"
        b"newmtl Bare\nNs 90.000000\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nillum 2\n")


@pytest.fixture
def blender_file(tmp_path):
    _png(tmp_path / "orm.png", 4, 4, lambda x, y: (255, x * 60, y * 60))  # r occlusion, g roughness, b metallic
    _png(tmp_path / "rough.png", 4, 1, lambda x, y: (x * 80, x * 80, x * 80))
    path = tmp_path / "scene.mtl"
    path.write_bytes(HEADER + BODY)
    return str(path)


@pytest.mark.parametrize("header, blender", [
    (HEADER, True),
    (b"# Blender MTL File: 'None'\n# Material Count: 1\n", True),  # the Python exporter (2.8-3.x)
    (b"\xef\xbb\xbf# Blender v2.79 (sub 0) MTL File: 'x.blend'\n", True),
    (b"# 3ds Max Wavefront OBJ Exporter v0.97b\n", False),
    (b"", False),
    (b"newmtl a\n# Blender MTL File\n", True),  # (the first five lines)
    (b"\n\n\n\n\n\n# Blender MTL File\n", False),
])
def test_auto_reads_the_header(header, blender):
    doc = parse(header + b"newmtl x\nKd 1 1 1\n")
    assert written_by_blender(doc) is blender
    assert convention(doc) == ("blender" if blender else "spec")
    assert convention(doc, "spec") == "spec" and convention(doc, "blender") == "blender"


def _usd(src, out, conv="auto"):
    os.makedirs(os.path.dirname(out), exist_ok=True)
    r = convert_one(Task.of(src, out, force=True, convention=conv))
    assert r.ok, r.messages
    from pxr import Usd, UsdShade

    stage = Usd.Stage.Open(out)
    _STAGES.append(stage)  # (a prim lives as long as its stage)
    return {p.GetName(): UsdShade.Material(p) for p in stage.Traverse() if p.IsA(UsdShade.Material)}


_STAGES: list = []


def _source(material, inp):
    """(file name, channel) of the texture connected to a UsdPreviewSurface input, or its value."""
    from pxr import UsdShade

    shader = material.ComputeSurfaceSource()[0]
    i = shader.GetInput(inp)
    if not i:
        return None
    if i.HasConnectedSource():
        src = i.GetConnectedSources()[0][0]
        tex = UsdShade.Shader(src.source.GetPrim())
        return os.path.basename(tex.GetInput("file").Get().path), src.sourceName
    return i.Get()


def test_blender_maps_become_roughness_and_metallic_textures(blender_file, tmp_path):
    mats = _usd(blender_file, str(tmp_path / "out" / "scene.usda"))
    assert _source(mats["Metal"], "roughness") == ("orm.png", "g")
    assert _source(mats["Metal"], "metallic") == ("orm.png", "b")
    assert _source(mats["Metal"], "useSpecularWorkflow") == 0
    assert _source(mats["Plain"], "roughness") == ("rough.png", "r")  # the texture itself: not baked, not inverted
    # Ns by Blender's own inverse: Ns = 1000 (1 - r)^2
    assert _source(mats["Bare"], "roughness") == pytest.approx(1 - (90 / 1000) ** 0.5, abs=1e-6)
    assert not [f for f in os.listdir(tmp_path / "out") if f.endswith(".png")]  # nothing baked


def test_the_spec_convention_bakes_map_ns_as_before(blender_file, tmp_path):
    mats = _usd(blender_file, str(tmp_path / "out" / "scene.usda"), "spec")
    assert _source(mats["Plain"], "roughness")[0] == "scene_Plain_roughness.png"
    assert _source(mats["Metal"], "metallic") is None
    assert _source(mats["Bare"], "roughness") == pytest.approx((2 / 92) ** 0.25, abs=1e-6)


def test_a_file_without_the_header_is_read_by_the_spec_unless_asked(blender_file, tmp_path):
    bare = tmp_path / "bare.mtl"
    bare.write_bytes(BODY)
    assert _source(_usd(str(bare), str(tmp_path / "o1" / "bare.usda"))["Plain"], "roughness")[0] == \
        "bare_Plain_roughness.png"
    assert _source(_usd(str(bare), str(tmp_path / "o2" / "bare.usda"), "blender")["Plain"], "roughness") == \
        ("rough.png", "r")


def test_the_way_back_keeps_the_statements_and_the_convention(blender_file, tmp_path):
    usd = str(tmp_path / "out" / "scene.usda")
    _usd(blender_file, usd)
    mtl = str(tmp_path / "out" / "back.mtl")
    assert convert_one(Task.of(usd, mtl)).ok
    with open(mtl, "rb") as f:
        doc = parse(f.read())
    assert convention(doc) == "blender"  # the header says so: converted again, it reads the same
    m = {x.name: x for x in doc.materials}
    assert m["Metal"].get("map_Ns").options["imfchan"] == "g" and m["Metal"].get("refl").options["imfchan"] == "b"
    assert m["Metal"].get("Ns") == 250 and m["Plain"].get("Ns") == 360 and m["Bare"].get("Ns") == 90
    assert m["Metal"].get("map_Pm") is None


def test_the_preview_reads_map_ns_as_blenders_roughness(blender_file):
    with open(blender_file, "rb") as f:
        plain = parse(f.read()).materials[1]
    pm = preview_material(plain)
    assert pm.maps["map_Ns"].remap == "roughness" and pm.Ns == 1000.0
    spec = preview_material(plain, "spec")
    assert spec.maps["map_Ns"].remap is None and spec.Ns == 360.0
    t = np.linspace(0, 1, 11, dtype=np.float64)
    img = TextureImage(np.stack([np.rint(t * 255)] * 3 + [np.full(11, 255.0)], axis=-1)[None].astype(np.uint8),
                       False, 3)
    out = remapped(img, "roughness").pixels[0]
    want = 1000.0 * (1.0 - np.rint(t * 255) / 255.0) ** 2  # Blender's Ns of each texel's roughness
    assert np.allclose(pm.Ns * out[:, 0].astype(np.float64), want, rtol=1e-6, atol=1e-3)
    assert np.all(out[:, 3] == 1.0)


def test_render_with_either_convention_matches_its_reference(blender_file):
    """The GPU preview and the float64 reference read the remapped texture alike."""
    pytest.importorskip("moderngl")
    from mtlstudio import api

    for conv in ("blender", "spec"):
        gpu = api.render(blender_file, "Plain", size=48, convention=conv)
        ref = api.render(blender_file, "Plain", size=48, convention=conv, reference=True)
        assert np.all(np.isfinite(gpu)) and np.abs(gpu - ref).mean() < 2e-3, conv
    assert np.abs(api.render(blender_file, "Plain", size=48, convention="blender")
                  - api.render(blender_file, "Plain", size=48, convention="spec")).max() > 0.01
