"""Normals for an OBJ without ``vn`` follow its smoothing groups (the ``s`` statement).

No ``s``, ``s off`` or ``s 0``: each face is flat (its own normal, even where its vertices are
shared, as on a wall of quads); faces sharing ``s N`` are smoothed with each other only.  One
function (``smooth_normals``) serves every reader of geometry: USD export, thumbnails,
``render --mesh`` and the editor (all through ``geometry.model.load_model`` or ``usd.export``)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import per_corner

from mtlstudio.geometry.model import load_model
from mtlstudio.geometry.obj import parse_obj, smooth_normals
from mtlstudio.geometry.obj_careful import parse_careful

# a 2x1 wall of two quads sharing an edge, then a roof bent along the same edge line, 90 degrees
WALL = b"""v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0
v 2 1 0
v 0 1 1
v 1 1 1
%(wall)s
f 1 2 5 4
f 2 3 6 5
%(roof)s
f 4 5 8 7
"""


def normals(data: bytes, parse=parse_obj) -> np.ndarray:
    model = parse(data)
    smooth_normals(model)
    return np.vstack([p.normals for p in model.parts])


@pytest.mark.parametrize("parse", [parse_obj, parse_careful])
@pytest.mark.parametrize("wall, roof", [(b"", b""), (b"s off", b""), (b"s 0", b"s off"), (b"s 1", b"s 2")])
def test_faces_in_no_group_or_in_groups_of_their_own_are_flat(parse, wall, roof):
    """regr01's walls: shared vertices, no ``s``: every corner has its face's normal exactly."""
    n = normals(WALL % {b"wall": wall, b"roof": roof}, parse)
    assert np.array_equal(n[:12], np.tile([0.0, 0.0, 1.0], (12, 1)))  # the wall faces +z
    assert np.array_equal(n[12:], np.tile([0.0, -1.0, 0.0], (6, 1)))  # the roof, folded over


@pytest.mark.parametrize("parse", [parse_obj, parse_careful])
def test_one_group_is_smoothed_across_its_faces_and_materials(parse):
    data = (WALL % {b"wall": b"s 1", b"roof": b"usemtl other"}).replace(b"f 4 5 8 7", b"f 4 5 8 7")
    n = normals(data, parse)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    # vertex 5 (1,1,0) is on the wall and the roof: both in group 1 (s carries on past usemtl)
    roof = n[12:]
    assert not np.allclose(roof, [0.0, -1.0, 0.0])
    assert np.all(roof[:, 2] > 0) or np.all(roof[:, 1] < 0)
    # the wall's bottom edge, vertices 1-3, touch only wall faces: still exactly +z
    model = parse(data)
    smooth_normals(model)
    wall = model.parts[0]
    bottom = wall.position_index < 3
    assert np.allclose(wall.normals[bottom], [0.0, 0.0, 1.0])


def test_two_groups_meeting_at_an_edge_keep_a_crease():
    data = WALL % {b"wall": b"s 1", b"roof": b"s 2"}
    n = normals(data)
    assert np.allclose(n[:12], [0.0, 0.0, 1.0]) and np.allclose(n[12:], [0.0, -1.0, 0.0])


def test_normals_from_the_file_are_kept():
    data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 0\ns 1\nf 1//1 2//1 3//1\n"
    assert np.array_equal(normals(data), np.tile([1.0, 0.0, 0.0], (3, 1)))


def test_degenerate_faces_give_no_nan():
    data = b"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\ns 1\nf 1 2 4\nf 1 2 3\n"
    n = normals(data)
    assert np.all(np.isfinite(n))


def test_every_geometry_reader_gets_the_rule(tmp_path):
    """load_model (thumbnails, render --mesh, the editor) and the USD export give flat walls."""
    from pxr import Usd, UsdGeom

    from mtlstudio.usd.export import convert_obj

    path = tmp_path / "wall.obj"
    path.write_bytes(WALL % {b"wall": b"", b"roof": b""})
    model = load_model(str(path), fit=False)
    mesh = model.parts[0][1]
    assert np.allclose(mesh.normals[:12], [0.0, 0.0, 1.0])
    out = tmp_path / "wall.usda"
    convert_obj(str(path), str(out))
    stage = Usd.Stage.Open(str(out))
    meshes = [UsdGeom.Mesh(p) for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    got = np.vstack([per_corner(m)[0] for m in meshes])
    assert len(got) == 12 and np.allclose(got[:8], [0.0, 0.0, 1.0]) and np.allclose(got[8:], [0.0, -1.0, 0.0])
