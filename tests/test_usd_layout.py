"""OBJ -> USD layout: one Mesh per OBJ object (``o``), GeomSubsets per material and per ``g`` group."""

from __future__ import annotations

import os

import pytest
from helpers import SAMPLES, corpus_params, per_corner

from mtlstudio.batch.convert import Task, convert_one

OBJ = b"""mtllib m.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
%s
usemtl red
f 1 2 3
f 1 3 4
%s
usemtl blue
f 1 2 6 5
%s
f 2 3 6
"""
MTL = b"newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n"


def _convert(tmp_path, obj: bytes):
    from pxr import Usd, UsdGeom

    (tmp_path / "m.mtl").write_bytes(MTL)
    (tmp_path / "a.obj").write_bytes(obj)
    out = tmp_path / "a.usda"
    r = convert_one(Task.of(str(tmp_path / "a.obj"), str(out)))
    assert r.ok, r.messages
    stage = Usd.Stage.Open(str(out))
    meshes = {p.GetName(): UsdGeom.Mesh(p) for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)}
    return stage, meshes


def _subsets(mesh, family):
    from pxr import UsdGeom

    return {s.GetPrim().GetName(): list(s.GetIndicesAttr().Get())
            for s in UsdGeom.Subset.GetGeomSubsets(mesh, "face", family)}


def test_groups_of_one_object_are_subsets_of_its_mesh(tmp_path):
    _, meshes = _convert(tmp_path, OBJ % (b"o chair\ng seat", b"g back", b"g legs"))
    assert list(meshes) == ["chair"]
    chair = meshes["chair"]
    assert _subsets(chair, "group") == {"seat": [0, 1], "back": [2], "legs": [3]}
    assert _subsets(chair, "materialBind") == {"red": [0, 1], "blue": [2, 3]}


def test_each_object_is_a_mesh(tmp_path):
    _, meshes = _convert(tmp_path, OBJ % (b"o seat", b"o back", b"g back_part"))
    assert list(meshes) == ["seat", "back"]
    assert len(meshes["seat"].GetFaceVertexCountsAttr().Get()) == 2
    assert not _subsets(meshes["seat"], "group")  # (one group, the whole mesh: no subset)
    assert _subsets(meshes["back"], "group") == {"back_part": [1]}


@pytest.mark.parametrize("groups", [(b"g a", b"g b", b"g c"), (b"", b"", b"")])
def test_a_file_without_objects_is_one_mesh(tmp_path, groups):
    """3ds Max writes only g groups: one mesh, its groups as subsets (as Blender imports it)."""
    _, meshes = _convert(tmp_path, OBJ % groups)
    assert list(meshes) == ["mesh"]
    assert _subsets(meshes["mesh"], "group") == ({"a": [0, 1], "b": [2], "c": [3]} if groups[0] else {})


def test_the_layout_validates(tmp_path):
    from mtlstudio.usd.package import validate

    _convert(tmp_path, OBJ % (b"o chair\ng seat", b"g back", b"g legs"))
    assert validate(str(tmp_path / "a.usda")) == []


CUBE_V = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
CUBE_F = [(1, 4, 3, 2), (5, 6, 7, 8), (1, 2, 6, 5), (2, 3, 7, 6), (3, 4, 8, 7), (4, 1, 5, 8)]
FACE_N = [(0, 0, -1), (0, 0, 1), (0, -1, 0), (1, 0, 0), (0, 1, 0), (-1, 0, 0)]
CORNER_N = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]


def _cube(case: str):
    """A cube OBJ whose normals / uvs are per face (``flat``), per point with uv seams (``smooth``)
    or neither (``mixed``), and what each corner's normal and uv are."""
    normals = FACE_N if case == "flat" else CORNER_N
    uvs = [(i / 8, (i * 3 % 8) / 8) for i in range(24)]
    text = CUBE_V + b"".join(b"vn %d %d %d\n" % n for n in normals) + b"".join(b"vt %g %g\n" % t for t in uvs)
    text += b"usemtl red\n"
    per_n, per_uv = [], []
    for k, face in enumerate(CUBE_F):
        corners = []
        for j, v in enumerate(face):
            n = k + 1 if case == "flat" else 2 if (case, k, j) == ("mixed", 0, 0) else v
            t = {"flat": v, "smooth": (k * 4 + j) % 12 + 1, "mixed": k * 4 + j + 1}[case]
            corners.append(b"%d/%d/%d" % (v, t, n))
            per_n.append(normals[n - 1])
            per_uv.append(uvs[t - 1])
        text += b"f " + b" ".join(corners) + b"\n"
    return b"mtllib m.mtl\n" + text, per_n, per_uv


@pytest.mark.parametrize("case, want", [
    ("flat", ("uniform", "vertex", False)),  # face normals: one per face; st one per point
    ("smooth", ("vertex", "faceVarying", True)),  # vn as v: one per point; st with seams, indexed
    ("mixed", ("faceVarying", "faceVarying", False)),  # one corner off its point's and face's normal; every st its own
])
def test_normals_and_st_are_written_compactly_and_say_the_same(tmp_path, case, want):
    import numpy as np

    obj, per_n, per_uv = _cube(case)
    _, meshes = _convert(tmp_path, obj)
    n, uv, n_how, uv_how, uv_indexed = per_corner(meshes["mesh"])
    assert (n_how, uv_how, uv_indexed) == want
    assert np.array_equal(n, np.asarray(per_n, np.float32)) and np.array_equal(uv, np.asarray(per_uv, np.float32))


@pytest.mark.parametrize("obj", corpus_params("**/*.obj"))
def test_every_corpus_mesh_says_the_reader_s_normals_and_st_exactly(tmp_path, obj):
    """Compacted or not, each corner's normal and st in the USD are the reader's (-0 written as 0)."""
    import numpy as np
    from pxr import Usd, UsdGeom

    from mtlstudio.geometry.obj import parse_obj, smooth_normals
    from mtlstudio.usd.export import Report
    from mtlstudio.usd.mesh import mesh_arrays

    out = tmp_path / "a.usdc"
    convert_one(Task.of(obj, str(out), format="usdc"))  # (ok or not: a corpus file may have errors of its own)
    with open(obj, "rb") as f:
        model = parse_obj(f.read())
    smooth_normals(model)
    arr = mesh_arrays(model, Report())
    stage = Usd.Stage.Open(str(out))
    meshes = [UsdGeom.Mesh(p) for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    assert len(meshes) == len(arr.groups)
    for k, mesh in enumerate(meshes):
        c0, c1 = int(arr.corner_at[arr.starts[k]]), int(arr.corner_at[arr.stops[k]])
        n, uv, *_ = per_corner(mesh)
        assert np.array_equal(n, arr.normals[c0:c1], equal_nan=True) and not np.signbit(n[n == 0]).any()
        if uv is not None:
            assert np.array_equal(uv, arr.uvs[c0:c1], equal_nan=True)


def test_a_mesh_without_vt_gets_no_st_though_its_materials_other_mesh_has_them(tmp_path):
    """st is decided per mesh: an object whose faces have no vt writes no primvars:st even when
    another object with the same material has uvs (the decision was per material)."""
    from pxr import Usd, UsdGeom

    (tmp_path / "a.mtl").write_bytes(b"newmtl wood\nKd 1 1 1\n")
    (tmp_path / "a.obj").write_bytes(b"mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                     b"o With\nusemtl wood\nf 1/1 2/2 3/3\no Without\nusemtl wood\nf 1 2 3\n")
    out = tmp_path / "a.usda"
    assert convert_one(Task.of(str(tmp_path / "a.obj"), str(out))).ok
    stage = Usd.Stage.Open(str(out))
    st = {p.GetName(): UsdGeom.PrimvarsAPI(p).HasPrimvar("st") for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)}
    assert st == {"With": True, "Without": False}


def test_obj_meshes_are_double_sided_unless_asked(tmp_path):
    """OBJ has no sides and real files are wound both ways (the sample's pyramid inside out): every
    mesh says doubleSided = true, and --single-sided leaves it out."""
    from pxr import Usd, UsdGeom

    from mtlstudio.cli import main

    scene = os.path.join(SAMPLES, "studio_scene.obj")
    for flags, want in (([], True), (["--single-sided"], False)):
        out = tmp_path / ("one" if flags else "two")
        assert main(["convert", scene, "-o", str(out), *flags]) == 0
        stage = Usd.Stage.Open(str(out / "studio_scene.usda"))
        sides = {UsdGeom.Mesh(p).GetDoubleSidedAttr().Get() for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)}
        assert sides == {want}
        assert main(["check", str(out / "studio_scene.usda")]) == 0
