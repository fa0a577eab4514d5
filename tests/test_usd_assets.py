"""Whole USD assets seen: meshes, bindings, instancing, up axis and cameras (usd/asset.py), in
``thumbs`` and ``render --mesh``; and the thumbnail of an OBJ's usdz equal to the OBJ's own under
``--model usdpreviewsurface``.  Every asset is written here, each reproducing one producer's habit."""

from __future__ import annotations

import glob
import os

import numpy as np
import pytest

from helpers import CORPUS, SAMPLES, STUDIO, corpus_files
from mtlstudio.app.models import materials_for
from mtlstudio.cli import main
from mtlstudio.usd.asset import load_asset


def _material(name: str, rgb: tuple, extra: str = "") -> str:
    return f"""
    def Material "{name}"
    {{
        token outputs:surface.connect = </World/Looks/{name}/S.outputs:surface>
        def Shader "S"
        {{
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor = ({rgb[0]}, {rgb[1]}, {rgb[2]})
            float inputs:roughness = 0.6
            token outputs:surface
        }}{extra}
    }}"""


QUADS = """
        point3f[] points = [(0,0,0), (1,0,0), (1,1,0), (0,1,0), (2,0,0), (2,1,0)]
        int[] faceVertexCounts = [4, 4]
        int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 5, 2]
        uniform token subdivisionScheme = "none"
"""


def _bound_quad(material: str, lines: str) -> str:
    """A one-quad mesh bound to /World/Looks/<material>, with these extra attribute lines."""
    return f"""
    def Mesh "M" (prepend apiSchemas = ["MaterialBindingAPI"])
    {{
        point3f[] points = [(0,0,0), (1,0,0), (1,1,0), (0,1,0)]
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]{lines}
        rel material:binding = </World/Looks/{material}>
    }}
"""


def _stage(body: str, looks: str = "", head: str = "") -> str:
    return f"""#usda 1.0
(
    defaultPrim = "World"
    {head}
)
def Xform "World"
{{
{body}
    def Scope "Looks"
    {{{looks}
    }}
}}
"""


def _write(tmp_path, text: str, name: str = "asset.usda") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _area(mesh) -> float:
    t = mesh.positions[mesh.indices]
    return float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum() / 2)


def _pixels(path) -> np.ndarray:
    from mtlstudio.images import read_image

    return read_image(str(path)).pixels.astype(np.float64) / 255.0


def _load(path, **kw):
    return load_asset(path, scratch=None, **kw)


def test_subsets_direct_and_collection_bindings(tmp_path):
    body = f"""
    def Mesh "A" (prepend apiSchemas = ["MaterialBindingAPI"])
    {{{QUADS}
        rel material:binding = </World/Looks/Blue>
        def GeomSubset "right" (prepend apiSchemas = ["MaterialBindingAPI"])
        {{
            uniform token elementType = "face"
            uniform token familyName = "materialBind"
            int[] indices = [1]
            rel material:binding = </World/Looks/Red>
        }}
    }}
    def Xform "Group" (prepend apiSchemas = ["MaterialBindingAPI", "CollectionAPI:greens"])
    {{
        uniform token collection:greens:expansionRule = "expandPrims"
        rel collection:greens:includes = </World/Group/B>
        rel material:binding:collection:greens = [</World/Group.collection:greens>, </World/Looks/Green>]
        def Mesh "B"
        {{{QUADS}
            double3 xformOp:translate = (0, 2, 0)
            uniform token[] xformOpOrder = ["xformOp:translate"]
        }}
    }}
"""
    looks = _material("Blue", (0, 0, 1)) + _material("Red", (1, 0, 0)) + _material("Green", (0, 1, 0))
    asset = _load(_write(tmp_path, _stage(body, looks)))
    got = {s.name: (s.value("diffuseColor"), len(m.indices)) for s, m in asset.parts}
    assert got == {"Blue": ((0, 0, 1), 2), "Red": ((1, 0, 0), 2), "Green": ((0, 1, 0), 4)}, got
    assert asset.fit.radius > 0 and asset.notes == []


def test_left_handed_holes_and_concave_faces(tmp_path):
    # an L of six corners (concave), a hole face, and the same triangle twice, once leftHanded
    body = """
    def Mesh "L"
    {
        point3f[] points = [(0,0,0), (2,0,0), (2,1,0), (1,1,0), (1,2,0), (0,2,0), (5,5,0), (6,5,0), (6,6,0)]
        int[] faceVertexCounts = [6, 3]
        int[] faceVertexIndices = [0, 1, 2, 3, 4, 5, 6, 7, 8]
        int[] holeIndices = [1]
        uniform token subdivisionScheme = "none"
    }
    def Mesh "Left"
    {
        point3f[] points = [(0,0,1), (1,0,1), (0,1,1)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
        uniform token orientation = "leftHanded"
        uniform token subdivisionScheme = "none"
    }
"""
    asset = _load(_write(tmp_path, _stage(body)), fit=False)
    (surf, mesh), = asset.parts  # one displayColor grey for both
    assert surf.name == "displayColor" and surf.value("diffuseColor") == (0.5, 0.5, 0.5)
    assert len(mesh.indices) == 4 + 1  # the hole face left out
    assert _area(mesh) == pytest.approx(3.0 + 0.5)  # ear-clipped: the L's own area, not a fan's
    left = mesh.normals[mesh.positions[:, 2] == 1.0]
    assert np.allclose(left, (0, 0, -1))  # wound the other way round: facing -Z
    assert np.allclose(mesh.normals[mesh.positions[:, 2] == 0.0], (0, 0, 1))


def test_point_instancer_native_instances_purpose_and_visibility(tmp_path):
    tri = """
            point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]
            int[] faceVertexCounts = [3]
            int[] faceVertexIndices = [0, 1, 2]
            uniform token subdivisionScheme = "none"
"""
    body = f"""
    def PointInstancer "Scatter"
    {{
        point3f[] positions = [(10, 0, 0), (20, 0, 0), (30, 0, 0)]
        int[] protoIndices = [0, 0, 0]
        rel prototypes = </World/Scatter/Protos/P>
        def Scope "Protos"
        {{
            def Mesh "P"
            {{{tri}
            }}
        }}
    }}
    def Xform "Proto" (active = false)
    {{
        def Mesh "T"
        {{{tri}
        }}
    }}
    def Xform "I1" (instanceable = true
                    references = </World/Proto>)
    {{
        double3 xformOp:translate = (0, 5, 0)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }}
    def Xform "Guide"
    {{
        uniform token purpose = "guide"
        def Mesh "G"
        {{{tri}
        }}
    }}
    def Mesh "Hidden"
    {{{tri}
        token visibility = "invisible"
    }}
"""
    text = _stage(body).replace('def Xform "Proto" (active = false)', 'class Xform "Proto"')
    asset = _load(_write(tmp_path, text), fit=False)
    (surf, mesh), = asset.parts
    assert len(mesh.indices) == 3 + 1  # three instances and one native instance; no guide, no hidden mesh
    xs = sorted({round(float(x)) for x in mesh.positions[:, 0]})
    assert xs == [0, 1, 10, 11, 20, 21, 30, 31]
    assert np.isclose(mesh.positions[:, 1], 5.0).any()  # the native instance, moved by its xform


def test_st_primvar_named_by_the_material_indexed(tmp_path):
    # the reader's varname is connected to the material's interface input, as usdzconvert writes it
    looks = """
    def Material "Tex"
    {
        token inputs:frame:stPrimvarName = "UVMap"
        token outputs:surface.connect = </World/Looks/Tex/S.outputs:surface>
        def Shader "S"
        {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor.connect = </World/Looks/Tex/T.outputs:rgb>
            token outputs:surface
        }
        def Shader "T"
        {
            uniform token info:id = "UsdUVTexture"
            asset inputs:file = @tex.png@
            float2 inputs:st.connect = </World/Looks/Tex/R.outputs:result>
            float3 outputs:rgb
        }
        def Shader "R"
        {
            uniform token info:id = "UsdPrimvarReader_float2"
            token inputs:varname.connect = </World/Looks/Tex.inputs:frame:stPrimvarName>
            float2 outputs:result
        }
    }"""
    body = _bound_quad("Tex", """
        texCoord2f[] primvars:st = [(9, 9)] (interpolation = "constant")
        texCoord2f[] primvars:UVMap = [(0, 0), (1, 1)] (interpolation = "faceVarying")
        int[] primvars:UVMap:indices = [0, 1, 1, 0]
        uniform token subdivisionScheme = "none"
""")
    asset = _load(_write(tmp_path, _stage(body, looks)), fit=False)
    (surf, mesh), = asset.parts
    assert "diffuseColor" in surf.textures
    by_corner = {tuple(p): tuple(uv) for p, uv in zip(np.round(mesh.positions, 6), mesh.uvs)}
    assert by_corner[(0.0, 0.0, 0.0)] == (0.0, 0.0) and by_corner[(1.0, 0.0, 0.0)] == (1.0, 1.0)
    assert by_corner[(0.0, 1.0, 0.0)] == (0.0, 0.0)


def test_z_up_asset_stands_upright_and_its_camera_is_used(tmp_path):
    # a tall box along +Z in a Z-up stage, and a camera on -Y looking at it along +Y, +Z up
    body = """
    def Mesh "Tower"
    {
        point3f[] points = [(-1,-1,0), (1,-1,0), (1,1,0), (-1,1,0), (-1,-1,8), (1,-1,8), (1,1,8), (-1,1,8)]
        int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]
        int[] faceVertexIndices = [0,3,2,1, 4,5,6,7, 0,1,5,4, 1,2,6,5, 2,3,7,6, 3,0,4,7]
        uniform token subdivisionScheme = "none"
    }
    def Camera "Cam"
    {
        float focalLength = 35
        float horizontalAperture = 36
        float verticalAperture = 24
        double3 xformOp:translate = (0, -30, 4)
        float3 xformOp:rotateXYZ = (90, 0, 0)
        uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateXYZ"]
    }
"""
    path = _write(tmp_path, _stage(body, head='upAxis = "Z"'))
    asset = _load(path)
    (_, mesh), = asset.parts
    extent = mesh.positions.max(axis=0) - mesh.positions.min(axis=0)
    assert extent[1] > 3 * extent[0] and extent[1] > 3 * extent[2]  # tall along the preview's +Y
    cam = asset.camera
    assert cam is not None and cam.name == "/World/Cam"
    assert np.allclose(cam.up, (0, 1, 0), atol=1e-9)  # its +Y was the stage's +Z: up the screen
    assert cam.position[2] > 5 and abs(cam.position[0]) < 1e-9  # in front of the tower, on +Z
    assert cam.fov_deg == pytest.approx(2 * np.degrees(np.arctan(18 / 35)))  # the wider (horizontal) angle
    assert _load(path, up="y").camera.up[2] == pytest.approx(1.0)  # --up y: as written
    out = tmp_path / "t"
    assert main(["thumbs", path, "-o", str(out), "--size", "64", "--jobs", "1"]) == 0
    alpha = _pixels(out / "asset.png")[..., 3] > 0.5
    rows, cols = np.flatnonzero(alpha.any(axis=1)), np.flatnonzero(alpha.any(axis=0))
    assert rows[-1] - rows[0] > 2 * (cols[-1] - cols[0])  # drawn standing, through its camera


def test_display_color_materialx_fallback_and_cage(tmp_path, capsys):
    looks = """
    def Material "X"
    {
        token outputs:mtlx:surface.connect = </World/Looks/X/SS.outputs:out>
        def Shader "SS"
        {
            uniform token info:id = "ND_standard_surface_surfaceshader"
            token outputs:out
        }
    }"""
    body = _bound_quad("X", """
        color3f[] primvars:displayColor = [(0.8, 0.2, 0.1)] (interpolation = "constant")
        float[] primvars:displayOpacity = [0.5] (interpolation = "constant")""")
    asset = _load(_write(tmp_path, _stage(body, looks)))
    (surf, _), = asset.parts
    assert surf.value("diffuseColor") == pytest.approx((0.8, 0.2, 0.1)) and surf.value("opacity") == 0.5
    assert any("ND_standard_surface_surfaceshader" in n and "displayColor is shown" in n for n in asset.notes)
    assert "1 subdivision surface(s) drawn as their control cage" in asset.notes


def test_broken_topology_is_a_note_and_an_empty_stage_no_thumbnail(tmp_path, capsys):
    body = """
    def Mesh "Bad"
    {
        point3f[] points = [(0,0,0), (1,0,0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 7]
    }
"""
    path = _write(tmp_path, _stage(body))
    asset = _load(path)
    assert asset.parts == [] and "do not agree with its 2 points; not drawn" in asset.notes[0]
    # (a layer of an asset's materials, or one whose meshes are all broken: a note, no image, not a failure)
    assert main(["thumbs", path, "-o", str(tmp_path / "o"), "--jobs", "1", "--size", "32"]) == 0
    out, err = capsys.readouterr()
    assert "note: the stage has no mesh a viewer draws: no thumbnail" in err and "Traceback" not in err
    assert "0 thumbnail(s) written" in out and not (tmp_path / "o" / "asset.png").exists()


def test_a_sublayer_outside_the_folder_is_not_read(tmp_path, capsys):
    (tmp_path / "outside.usda").write_text(_stage(f'    def Mesh "Secret" {{{QUADS}    }}'))
    inner = tmp_path / "in"
    inner.mkdir()
    path = _write(inner, '#usda 1.0\n(\n    subLayers = [@../outside.usda@]\n)\n')
    assert main(["thumbs", path, "-o", str(tmp_path / "o"), "--jobs", "1", "--size", "32"]) == 1
    assert "outside its folder; not read (--allow-outside reads it)" in capsys.readouterr().err
    assert main(["render", STUDIO, "--mesh", path, "-o", str(tmp_path / "r.png"), "--size", "32"]) == 1
    assert "outside its folder" in capsys.readouterr().err


def test_render_mesh_usd_with_its_camera(tmp_path, capsys):
    usdz = tmp_path / "u" / "studio_scene.usdz"
    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "--format", "usdz", "-o", str(usdz.parent)]) == 0
    out = tmp_path / "r.png"
    assert main(["render", STUDIO, "-m", "brushed_metal", "--mesh", str(usdz), "-o", str(out), "--size", "48",
                 "--camera", "auto"]) == 0
    assert main(["render", STUDIO, "--mesh", str(usdz), "-o", str(out), "--camera", "asset"]) == 1
    assert "--camera asset: the model has no camera of its own" in capsys.readouterr().err
    assert main(["render", STUDIO, "-o", str(out), "--camera", "left"]) == 1
    assert "--camera must be asset, auto or X,Y,Z, got 'left'" in capsys.readouterr().err


def test_thumbs_of_a_folder_mixes_mtl_obj_and_usd(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "--format", "usdz", "-o", str(lib)]) == 0
    (lib / "one.usda").write_text(_stage(f'    def Mesh "M" {{{QUADS}    }}'))
    (lib / "red.mtl").write_text("newmtl red\nKd 1 0 0\n")
    out = tmp_path / "out"
    assert main(["thumbs", str(lib), "-o", str(out), "--size", "32", "--jobs", "1"]) == 0
    made = sorted(os.path.relpath(p, out) for p in glob.glob(str(out / "**" / "*.png"), recursive=True))
    assert made == ["one.png", os.path.join("red", "red.png"), "studio_scene.png"]


def _consistency_inputs():
    objs = [os.path.join(SAMPLES, "studio_scene.obj")] + corpus_files("**/*.obj")
    return [pytest.param(p, id=os.path.relpath(p, CORPUS) if p.startswith(CORPUS) else os.path.basename(p))
            for p in objs]


@pytest.mark.parametrize("obj", _consistency_inputs())
def test_thumbnail_of_an_objs_usdz_equals_the_objs_own(obj, tmp_path):
    """The promise of the export: its usdz, seen as a USD asset, looks as the OBJ does under the
    UsdPreviewSurface preview (same camera, same lights); measured per pixel."""
    stem = os.path.splitext(os.path.basename(obj))[0]
    assert main(["convert", obj, "--format", "usdz", "-o", str(tmp_path / "u")]) == 0
    common = ["--size", "64", "--jobs", "1"]
    assert main(["thumbs", obj, "-o", str(tmp_path / "a"), "--model", "usdpreviewsurface", *common]) == 0
    assert main(["thumbs", str(tmp_path / "u" / f"{stem}.usdz"), "-o", str(tmp_path / "b"), *common]) == 0
    a, b = _pixels(tmp_path / "a" / f"{stem}.png"), _pixels(tmp_path / "b" / f"{stem}.png")
    diff = np.abs(a - b).max(axis=-1)
    assert a[..., 3].mean() > 0.01  # (something is drawn)
    assert diff.mean() < 0.002 and np.quantile(diff, 0.999) < 0.05, (diff.mean(), diff.max())


def test_the_editor_previews_a_library_on_a_usd_asset(tmp_path, capsys):
    from mtlstudio.app.state import AppState

    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "--format", "usdz", "-o", str(tmp_path)]) == 0
    usdz = str(tmp_path / "studio_scene.usdz")
    st = AppState.open(STUDIO)
    st.show_model(usdz)
    assert st.view.model == st.view.mesh == usdz and st.view.up_axis == "Y"
    parts = [(surf.name, mesh) for surf, mesh in _load(usdz).parts]
    st.view.own_materials = True
    drawn = materials_for(st, parts)
    by_name = {m.name: m for m in st.materials}
    # each part takes the library's material of its name (the export kept the MTL names)
    assert [name for name, _ in parts] == ["glossy_plastic", "checker_wood", "neon_sign"]
    assert [tuple(pm.Kd) for pm, _ in drawn] == [tuple(by_name[n].get("Kd").values) for n, _ in parts]
    assert main(["edit", STUDIO, "--mesh", str(tmp_path / "nothere.usdz")]) == 1
    assert "--mesh" in capsys.readouterr().err


@pytest.mark.parametrize("double_sided", [False, True])
def test_a_mesh_that_is_not_double_sided_has_no_back(tmp_path, double_sided):
    """UsdGeom's doubleSided (false by default): seen from behind, a single-sided quad is not drawn
    (as AR Quick Look and RealityKit cull it), on the GPU and in the float64 reference."""
    lines = QUADS + ("        uniform bool doubleSided = 1\n" if double_sided else "")
    path = _write(tmp_path, _stage(f'    def Mesh "M" {{{lines}    }}'))
    (surf, mesh), = _load(path).parts
    assert mesh.single_sided is not double_sided
    for extra in ((), ("--reference",)):
        out = tmp_path / "back.png"
        assert main(["render", STUDIO, "--mesh", path, "--camera", "0,0,-3", "--size", "24", "-o", str(out),
                     *extra]) == 0
        drawn = bool(_pixels(out)[..., 3].max() > 0.5)
        assert drawn is double_sided, extra
