"""OBJ -> USD layout: one Mesh per OBJ object (``o``), GeomSubsets per material and per ``g`` group."""

from __future__ import annotations

import pytest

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
    r = convert_one(Task(str(tmp_path / "a.obj"), str(out), "usda"))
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
