"""USD -> MTL of files other tools wrote, each habit reproduced in a layer of our own: Blender's
(its roughness formula, its ``inputs:specular``, its fileless textures), the metallic workflow of
any other producer (Pr / Pm, not an invented Ns), what an MTL cannot hold (one line a file)."""

from __future__ import annotations

import struct

import pytest

from mtlstudio.cli import main
from mtlstudio.mtl.document import parse


def _f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


def _blender_material(name: str, ns: float, ks: float, extra: str = "") -> str:
    rough = _f32(1.0 - (ns / 1000.0) ** 0.5)  # Blender's OBJ importer: roughness = 1 - sqrt(Ns / 1000)
    return f"""
        def Material "{name}"
        {{
            token outputs:surface.connect = </root/_materials/{name}/Principled_BSDF.outputs:surface>
            def Shader "Principled_BSDF"
            {{
                uniform token info:id = "UsdPreviewSurface"
                color3f inputs:diffuseColor = (0.8, 0.5, 0.2)
                float inputs:ior = 1.45
                float inputs:metallic = 0
                float inputs:roughness = {rough!r}
                float inputs:specular = {ks!r}
                token outputs:surface
            }}{extra}
        }}"""


def _layer(materials: str, doc: str = 'doc = "Blender v5.0.1"') -> str:
    return f"""#usda 1.0
(
    {doc}
    metersPerUnit = 1
    upAxis = "Z"
)
def Xform "root"
{{
    def Scope "_materials"
    {{{materials}
    }}
}}
"""


def _back(tmp_path, text: str, *flags: str):
    src = tmp_path / "b.usda"
    src.write_text(text)
    assert main(["convert", str(src), "-o", str(tmp_path / "back"), *flags]) == 0
    data = (tmp_path / "back" / "b.mtl").read_bytes()
    return data, {m.name: m for m in parse(data).materials}


@pytest.mark.parametrize("ns, ks", [(96.0, 0.5), (800.0, 0.25), (10.0, 1.0), (500.0, 0.0)])
def test_blender_layers_come_back_with_their_ns_and_ks(tmp_path, ns, ks):
    fileless = """
            def Shader "Image_Texture"
            {
                uniform token info:id = "UsdUVTexture"
                float3 outputs:rgb
            }"""
    data, mats = _back(tmp_path, _layer(_blender_material("M", ns, ks, fileless)))
    m = mats["M"]
    assert m["Ns"] == pytest.approx(ns, rel=0.01)  # (the issue: Beckmann's read gave 6.8 for 96, 16097.8 for 800)
    assert tuple(m.get("Ks").values) == pytest.approx((ks, ks, ks), rel=0.01)
    assert data.startswith(b"# Blender MTL File conventions")  # (read back by --convention auto the same way)
    assert "Pr" not in m  # Blender's roughness is its exporter's Ns: not a Pr of the PBR extension


def test_the_convention_flag_overrides_the_metadata(tmp_path):
    text = _layer(_blender_material("M", 96.0, 0.5))
    _, mats = _back(tmp_path, text, "--convention", "spec", "--force")
    # (not Blender's: the schema's metallic workflow of any producer, its roughness a Pr)
    assert "Ns" not in mats["M"] and mats["M"]["Pr"] == pytest.approx(1 - 0.096 ** 0.5, rel=1e-6)
    _, mats = _back(tmp_path, text.replace('doc = "Blender v5.0.1"', ""), "--convention", "blender", "--force")
    assert mats["M"]["Ns"] == pytest.approx(96.0, rel=0.01)


def test_blender_named_as_creator_is_blender(tmp_path):
    text = _layer(_blender_material("M", 800.0, 0.5), doc='customLayerData = {string creator = "Blender v4.2.0"}')
    _, mats = _back(tmp_path, text)
    assert mats["M"]["Ns"] == pytest.approx(800.0, rel=0.01)


def test_the_metallic_workflow_of_another_producer_is_the_pbr_extension(tmp_path):
    (tmp_path / "rough.png").write_bytes(b"")  # (a name, not read)
    looks = """
        def Material "Gold"
        {
            token outputs:surface.connect = </root/_materials/Gold/S.outputs:surface>
            def Shader "S"
            {
                uniform token info:id = "UsdPreviewSurface"
                color3f inputs:diffuseColor = (1, 0.8, 0.3)
                float inputs:metallic = 1
                float inputs:roughness.connect = </root/_materials/Gold/R.outputs:g>
                token outputs:surface
            }
            def Shader "R"
            {
                uniform token info:id = "UsdUVTexture"
                asset inputs:file = @rough.png@
                float outputs:g
            }
        }
        def Material "Plastic"
        {
            token outputs:surface.connect = </root/_materials/Plastic/S.outputs:surface>
            def Shader "S"
            {
                uniform token info:id = "UsdPreviewSurface"
                float inputs:roughness = 0.3
                token outputs:surface
            }
        }"""
    _, mats = _back(tmp_path, _layer(looks, doc='doc = "usdzconvert preview 0.66"'))
    gold, plastic = mats["Gold"], mats["Plastic"]
    assert gold["Pm"] == 1.0 and "map_Pr" in gold and "Ns" not in gold and "map_Ns" not in gold
    assert plastic["Pr"] == pytest.approx(0.3) and "Ns" not in plastic


def test_what_an_mtl_cannot_hold_is_one_line_and_kept_as_comments(tmp_path, capsys):
    looks = "".join(f"""
        def Material "Leaf{i}"
        {{
            token outputs:surface.connect = </root/_materials/Leaf{i}/S.outputs:surface>
            def Shader "S"
            {{
                uniform token info:id = "UsdPreviewSurface"
                float inputs:opacity = 0.9
                float inputs:opacityThreshold = 0.5
                float inputs:occlusion = 0.7
                token outputs:surface
            }}
        }}""" for i in range(3))
    data, mats = _back(tmp_path, _layer(looks, doc=""))
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if "no statement" in ln]
    assert lines == ["{}: warning: an MTL has no statement for opacityThreshold ('Leaf0', and 2 more); occlusion "
                     "('Leaf0', and 2 more): kept as comments in the materials".format(tmp_path / "b.usda")]
    assert data.count(b"# opacityThreshold 0.5 ") == 3 and data.count(b"# occlusion 0.7 ") == 3
    assert mats["Leaf1"]["d"].factor == pytest.approx(0.9)
    # the comments stay the material's: its MTL converts again without complaint
    assert main(["check", str(tmp_path / "back" / "b.mtl")]) == 0


def _textured(name: str, texture_lines: str, more: str = "") -> str:
    """A material whose diffuseColor is a UsdUVTexture with these lines (and more shaders after it)."""
    return f"""
        def Material "{name}"
        {{
            token outputs:surface.connect = </root/_materials/{name}/S.outputs:surface>
            def Shader "S"
            {{
                uniform token info:id = "UsdPreviewSurface"
                color3f inputs:diffuseColor.connect = </root/_materials/{name}/T.outputs:rgb>
                token outputs:surface
            }}
            def Shader "T"
            {{
                uniform token info:id = "UsdUVTexture"{texture_lines}
                float3 outputs:rgb
            }}{more}
        }}"""


def test_a_missing_texture_file_is_kept_as_written_with_a_warning(tmp_path, capsys):
    looks = _textured("M", """
                asset inputs:file = @textures/gone.png@
                token inputs:wrapS = "clamp"
""")
    _, mats = _back(tmp_path, _layer(looks, doc=""))
    assert "texture file not found: map_Kd 'textures/gone.png'; kept as written" in capsys.readouterr().err
    tm = mats["M"].get("map_Kd")
    assert tm.path == "../textures/gone.png" and tm.options.get("clamp") is True


def test_a_rotated_texture_is_said_once_and_kept_as_a_comment(tmp_path, capsys):
    looks = _textured("Turned", """
                asset inputs:file = @b.usda@
                float2 inputs:st.connect = </root/_materials/Turned/X.outputs:result>""", """
            def Shader "X"
            {
                uniform token info:id = "UsdTransform2d"
                float inputs:rotation = 30
                float2 inputs:scale = (2, 2)
                float2 outputs:result
            }""")
    data, mats = _back(tmp_path, _layer(looks, doc=""))
    assert b"# diffuseColor texture turned 30 degrees" in data
    assert "UsdTransform2d rotation ('Turned')" in capsys.readouterr().err
    assert mats["Turned"].get("map_Kd").options["s"][:2] == (2.0, 2.0)
