"""USD -> OBJ + MTL (``convert X.usdz --format obj``, usd/to_obj.py): our own round trip
OBJ -> usdz -> OBJ gives back every face (its corners' positions, st and authored normals), its
material and its group, on the samples and the corpus; and USD habits of other producers (Z-up,
instancing, displayColor, mirrored and left-handed meshes) in files of our own."""

from __future__ import annotations

import collections
import glob
import os

import numpy as np
import pytest

from helpers import CORPUS, SAMPLES, corpus_files
from mtlstudio.cli import main
from mtlstudio.geometry.obj import parse_obj


def _faces(path: str, st: bool | None = None, normals: bool | None = None) -> collections.Counter:
    """Every face of an OBJ as (material, g group, o object, corners) -- a corner its position,
    its st (0 0 where it has none) and its normal where ``st`` / ``normals`` (None: where the file
    has any) -- counted (the order may change)."""
    m = parse_obj(open(path, "rb").read())
    st = any(p.uvs is not None for p in m.parts) if st is None else st
    normals = any(p.normals is not None for p in m.parts) if normals is None else normals
    owner = m.object_of_group()
    out = collections.Counter()
    for p in m.parts:
        t = len(p.position_index) // 3
        starts = np.flatnonzero(p.face_start) if p.face_start is not None else np.arange(t)
        for s, e in zip(starts.tolist(), [*starts[1:].tolist(), t]):
            rows = [3 * s, 3 * s + 1] + [3 * k + 2 for k in range(s, e)]
            corner = []
            for r in rows:
                c = tuple(np.float32(p.positions[r]).tolist())
                if st:
                    uv = p.uvs[r] if p.uvs is not None and (p.uv_known is None or p.uv_known[r]) else (0.0, 0.0)
                    c += tuple(np.float32(uv).round(6).tolist())
                if normals:
                    c += tuple(np.float32(p.normals[r] if p.normals is not None else (0, 0, 0)).round(5).tolist())
                corner.append(c)
            g = int(p.triangle_group[s]) if p.triangle_group is not None else -1
            group = m.objects[g] if g >= 0 and m.kinds[g] == "g" else None
            obj = m.objects[owner[g]] if g >= 0 and owner[g] >= 0 else None
            out[(p.material, group, obj, tuple(corner))] += 1
    return out


def _shape(key) -> tuple:
    """A face's key without its normals: material, group, object, corner positions."""
    return key[0], key[1], key[2], tuple(c[:3] for c in key[3])


def _inputs():
    objs = [os.path.join(SAMPLES, "studio_scene.obj")] + corpus_files("**/*.obj")
    return [pytest.param(p, id=os.path.relpath(p, CORPUS) if p.startswith(CORPUS) else os.path.basename(p))
            for p in objs]


@pytest.mark.parametrize("obj", _inputs())
def test_obj_to_usdz_to_obj_gives_back_every_face(obj, tmp_path, capsys):
    stem = os.path.splitext(os.path.basename(obj))[0]
    assert main(["convert", obj, "--format", "usdz", "-o", str(tmp_path / "u")]) == 0
    assert main(["convert", str(tmp_path / "u" / f"{stem}.usdz"), "--format", "obj", "-o", str(tmp_path / "b")]) == 0
    back = tmp_path / "b" / f"{stem}.obj"
    before = _faces(obj)
    m = parse_obj(open(obj, "rb").read())  # (an OBJ without vn comes back with the export's computed normals)
    after = _faces(str(back), st=any(p.uvs is not None for p in m.parts),
                   normals=any(p.normals is not None for p in m.parts))
    if any(k[2] is None for k in before):  # faces before any o: one mesh, "mesh", whose o comes back
        before = collections.Counter({(a, g, o or "mesh", c): n for (a, g, o, c), n in before.items()})
    # a vn of length 0 (spider's degenerate faces) is written as its face's normal: never (0, 0, 0) in USD
    zero = {_shape(k) for k in before if any(c[-3:] == (0.0, 0.0, 0.0) for c in k[3])} if m.parts and \
        any(p.normals is not None for p in m.parts) else set()
    assert collections.Counter({k: n for k, n in after.items() if _shape(k) not in zero}) == \
        collections.Counter({k: n for k, n in before.items() if _shape(k) not in zero})
    assert sum(after.values()) == sum(before.values())
    capsys.readouterr()
    main(["check", obj])
    missing_before = capsys.readouterr().out.count("[texture-missing]")
    assert main(["check", str(back)]) == 0  # its MTL, and every texture it names (out of the package), resolve
    assert capsys.readouterr().out.count("[texture-missing]") == missing_before  # (the corpus lacks some)


def _usda(tmp_path, body: str, head: str = "", looks: str = "") -> str:
    p = tmp_path / "a.usda"
    p.write_text(f"""#usda 1.0
(
    defaultPrim = "W"
    {head}
)
def Xform "W"
{{
{body}
    def Scope "Looks"
    {{{looks}
    }}
}}
""")
    return str(p)


TRI = """
        point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
        uniform token subdivisionScheme = "none"
"""

RED = """
        def Material "Red"
        {
            token outputs:surface.connect = </W/Looks/Red/S.outputs:surface>
            def Shader "S"
            {
                uniform token info:id = "UsdPreviewSurface"
                color3f inputs:diffuseColor = (1, 0, 0)
                token outputs:surface
            }
        }"""


def test_usd_habits_come_out_as_an_obj(tmp_path):
    body = f"""
    def Mesh "Bound" (prepend apiSchemas = ["MaterialBindingAPI"])
    {{{TRI}
        rel material:binding = </W/Looks/Red>
    }}
    def Mesh "Loose"
    {{{TRI}
        double3 xformOp:translate = (0, 0, 5)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }}
    def Mesh "Painted"
    {{{TRI}
        color3f[] primvars:displayColor = [(0, 0, 1)] (interpolation = "constant")
    }}
    def Mesh "Mirrored" (prepend apiSchemas = ["MaterialBindingAPI"])
    {{{TRI}
        float3 xformOp:scale = (-1, 1, 1)
        uniform token[] xformOpOrder = ["xformOp:scale"]
        rel material:binding = </W/Looks/Red>
    }}
    def PointInstancer "Many"
    {{
        point3f[] positions = [(10, 0, 0), (20, 0, 0)]
        int[] protoIndices = [0, 0]
        rel prototypes = </W/Many/P>
        def Mesh "P" (prepend apiSchemas = ["MaterialBindingAPI"])
        {{{TRI}
            rel material:binding = </W/Looks/Red>
        }}
    }}
"""
    src = _usda(tmp_path, body, head='upAxis = "Z"', looks=RED)
    assert main(["convert", src, "--format", "obj", "-o", str(tmp_path / "o")]) == 0
    text = (tmp_path / "o" / "a.obj").read_text()
    assert text.splitlines()[0].startswith("# converted from a.usda by mtlstudio; up axis: Z")
    faces = _faces(str(tmp_path / "o" / "a.obj"))
    by_object = collections.defaultdict(list)
    for (mat, _, obj, corners), n in faces.items():
        by_object[obj] += [(mat, corners)] * n
    assert [m for m, _ in by_object["Loose"]] == [None]  # unbound, written before any usemtl
    assert [m for m, _ in by_object["Painted"]] == ["displayColor_0000ff"]
    assert len(by_object["P"]) == 2 and {m for m, _ in by_object["P"]} == {"Red"}
    (mat, corners), = by_object["Mirrored"]
    p = np.array([c[:3] for c in corners])
    assert p[:, 0].min() == -1 and np.cross(p[1] - p[0], p[2] - p[0])[2] > 0  # mirrored, and wound back to face +Z
    mtl = (tmp_path / "o" / "a.mtl").read_text()
    assert "newmtl Red" in mtl and "newmtl displayColor_0000ff\n# displayColor of an unbound mesh\nKd 0 0 1" in mtl
    from mtlstudio.geometry.model import up_of

    assert up_of(str(tmp_path / "o" / "a.obj"), text.encode()) == "z"  # --up auto stands it upright


def test_format_obj_is_for_usd_inputs_and_keeps_what_exists(tmp_path, capsys):
    src = _usda(tmp_path, f'    def Mesh "M" {{{TRI}    }}')
    assert main(["convert", os.path.join(SAMPLES, "studio.mtl"), "--format", "obj", "-o", str(tmp_path / "o")]) == 1
    assert "--format obj writes a USD input as OBJ + MTL; an MTL library converts to usda" in capsys.readouterr().err
    (tmp_path / "o").mkdir(exist_ok=True)
    (tmp_path / "o" / "a.mtl").write_text("# mine\n")
    assert main(["convert", src, "--format", "obj", "-o", str(tmp_path / "o")]) == 1
    assert "a.mtl: error: exists (use --force to overwrite)" in capsys.readouterr().err
    assert (tmp_path / "o" / "a.mtl").read_text() == "# mine\n" and not (tmp_path / "o" / "a.obj").exists()
    assert main(["convert", src, "--format", "obj", "-o", str(tmp_path / "o"), "--force"]) == 0
    assert glob.glob(str(tmp_path / "o" / "a.*")) and "f 1 2 3" in (tmp_path / "o" / "a.obj").read_text()


def test_the_api_writes_obj_and_mtl(tmp_path):
    import mtlstudio

    src = _usda(tmp_path, f'    def Mesh "M" {{{TRI}    }}')
    res = mtlstudio.from_usd([src], tmp_path / "o", format="obj")
    assert list(res) == [str(tmp_path / "o" / "a.obj"), str(tmp_path / "o" / "a.mtl")]
    with pytest.raises(mtlstudio.OptionError, match="format must be mtl or obj"):
        mtlstudio.from_usd([src], tmp_path / "o", format="usdz")
