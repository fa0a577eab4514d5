"""One table of statements feeds every consumer: a row added to a copy of the table reaches the
parser, the editor's inspector, the docs and USD (mapped or kept), and comes back from USD."""

from __future__ import annotations

import os
import shutil

import pytest

from helpers import SAMPLES
from mtlstudio import docgen
from mtlstudio.app import panels
from mtlstudio.mtl import statements as st
from mtlstudio.mtl.check import check_document
from mtlstudio.mtl.document import parse

#: a scalar UsdPreviewSurface has no input for (kept in customData), and a map that feeds one
SPARKLE = st.Statement("Psp", st.SCALAR, "Sparkle", default=0.0, valid=(0.0, 1.0), group="pbr",
                       doc="Glitter strength (a test row).", widget=st.PBR_SLIDER)
CLEARCOAT_MAP = st.Statement("map_Pc", st.MAP, "Clearcoat map", colorspace="linear", options=("clamp", "s", "o"),
                             group="pbr", doc="Scalar clearcoat map (a test row).", widget=st.PBR_MAP_UI,
                             usd=st.Usd("texture", "clearcoat", "r", "raw", factor="Pc", prim="clearcoatTexture",
                                        how="UsdUVTexture .r, raw, scale = Pc"))


@pytest.fixture
def table():
    with st.using(st.STATEMENTS + (SPARKLE, CLEARCOAT_MAP)) as rows:
        yield rows


def test_the_parser_and_checker_know_the_new_rows(table):
    doc = parse(b"newmtl m\nPsp 0.25\nmap_Pc -s 2 2 tex.png\n")
    mat = doc.materials[0]
    assert mat.get("Psp") == 0.25 and mat.get("map_Pc").path == "tex.png"
    assert not [d for d in check_document(doc) if d.code == "unknown-statement"]
    assert [d.code for d in check_document(parse(b"newmtl m\nPsp 2\n"))] == ["out-of-range"]


def test_after_the_swap_the_rows_are_gone():
    assert "Psp" not in st.BY_KEYWORD
    codes = [d.code for d in check_document(parse(b"newmtl m\nPsp 0.25\n"))]
    assert codes == ["unknown-statement"]


def test_the_inspector_shows_them(table):
    rows = panels.inspector_rows()
    assert SPARKLE in rows and CLEARCOAT_MAP in panels.inspector_rows("map")
    assert panels.widget_label(SPARKLE) == "Psp  Sparkle (USD)"  # (the Blinn-Phong preview does not show it)
    assert "USD: kept in customData" in SPARKLE.tooltip and "USD only" in SPARKLE.tooltip
    assert "USD: inputs:clearcoat" in CLEARCOAT_MAP.tooltip


def test_the_docs_list_them(table):
    statements = docgen.statements_md()
    assert "| `Psp` |" in statements and "Glitter strength (a test row)." in statements
    mapping = docgen.usd_mapping_md()
    assert "| `Psp` | customData | kept |" in mapping
    assert "| `map_Pc` | `inputs:clearcoat` | UsdUVTexture .r, raw, scale = Pc |" in mapping


def test_usd_maps_or_keeps_them_and_brings_them_back(table, tmp_path):
    from pxr import Usd, UsdShade

    from mtlstudio.usd.export import convert_document, validate
    from mtlstudio.usd.importer import usd_to_mtl

    shutil.copyfile(os.path.join(SAMPLES, "textures", "disc_alpha.png"), tmp_path / "coat.png")
    src = tmp_path / "lib.mtl"
    src.write_bytes(b"newmtl m\nKd 0.5 0.5 0.5\nPc 0.5\nPsp 0.25\nmap_Pc -s 2 2 coat.png\n")
    out = tmp_path / "lib.usda"
    report = convert_document(parse(src.read_bytes()), str(src), str(out))
    assert validate(str(out)) == []
    assert "Psp" in report.kept["m"]
    stage = Usd.Stage.Open(str(out))
    prim = stage.GetPrimAtPath("/lib/Materials/m")
    assert prim.GetCustomData()["mtlstudio"]["Psp"] == 0.25
    shader = UsdShade.Shader(stage.GetPrimAtPath("/lib/Materials/m/PreviewSurface"))
    source = shader.GetInput("clearcoat").GetConnectedSources()[0][0]
    assert source.source.GetPrim().GetName() == "clearcoatTexture" and source.sourceName == "r"
    back = tmp_path / "back" / "lib.mtl"
    back.parent.mkdir()
    usd_to_mtl(str(out), str(back))
    mat = parse(back.read_bytes()).materials[0]
    assert mat.get("Psp") == 0.25 and mat.get("Pc") == 0.5 and mat.get("Kd").rgb == (0.5, 0.5, 0.5)
    assert mat.get("map_Pc").path == "../coat.png" and mat.get("map_Pc").option("s")[:2] == (2.0, 2.0)


#: the emissive map under another keyword: a row with a ``preview=`` entry (its feature, unit, sampler)
GLOW = st.Statement("map_Glow", st.MAP, "Glow map", colorspace="srgb", options=("clamp", "s", "o"), group="map",
                    doc="Multiplies Ke (a test row).", widget=st.MAP_UI,
                    preview=st.Preview(feature="HAS_MAP_KE", sampler="Ke", unit=3, needs="HAS_EMISSIVE"))


def _glow_table():
    return st.using(tuple(GLOW if r.keyword == "map_Ke" else r for r in st.STATEMENTS))


def _red_png(folder) -> str:
    import numpy as np

    from mtlstudio.images import write_image

    img = np.zeros((8, 8, 4), np.float32)
    img[..., 0] = img[..., 3] = 1.0
    write_image(str(folder / "red.png"), img)
    return "red.png"


def test_a_row_with_a_preview_entry_reaches_the_features_the_uniforms_and_the_shader(tmp_path):
    import numpy as np

    from mtlstudio.preview import features, gpu
    from mtlstudio.preview.pipeline import prepare_material, render_material
    from mtlstudio.preview.scene import DEFAULT_LIGHTS, Scene, Settings
    from mtlstudio.geometry.meshes import sphere as uv_sphere

    red = _red_png(tmp_path)
    text = f"newmtl m\nKd 0 0 0\nKs 0 0 0\nKe 1 1 1\nmap_Glow {red}\n".encode()
    settings = Settings(size=16)
    with _glow_table():
        mat = parse(text).materials[0]
        pm, _ = prepare_material(mat)
        assert "map_Glow" in pm.maps and "map_Ke" not in pm.maps
        f = features.scene_features(pm, DEFAULT_LIGHTS, (0.1, 0.1, 0.1), settings)
        assert "HAS_MAP_KE" in f and features.used_maps(f) == ["map_Glow"]
        assert gpu.map_units()["map_Glow"] == (3, "Ke") and "map_Ke" not in gpu.map_units()
        for reference in (False, True):  # the GPU's shader and the float64 twin alike
            img, _ = render_material(mat, str(tmp_path), uv_sphere(), Scene(DEFAULT_LIGHTS), settings,
                                     reference=reference)
            centre = img[8, 8, :3]
            assert centre[0] > 0.9 and centre[1] < 0.05 and centre[2] < 0.05, reference  # it sampled the red glow
    # the table swapped back: map_Glow is an unknown statement again, the sphere glows white (Ke 1)
    assert "map_Glow" not in gpu.map_units() and gpu.map_units()["map_Ke"] == (3, "Ke")
    img, _ = render_material(parse(text).materials[0], str(tmp_path), uv_sphere(), Scene(DEFAULT_LIGHTS), settings)
    assert np.all(img[8, 8, :3] > 0.9)
