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


def _cube_obj() -> bytes:
    v = b"".join(b"v %d %d %d\n" % (x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1))
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    return v + b"s 1\n" + b"".join(b"f %d %d %d %d\n" % q for q in quads)


def test_a_cube_in_one_smoothing_group_is_exact_at_every_corner():
    """Each quad counts once at each corner, weighted by its angle there (the fan counted two of
    its four corners twice: 19.5 degrees off)."""
    model = parse_obj(_cube_obj())
    smooth_normals(model)
    (part,) = model.parts
    want = part.positions / np.linalg.norm(part.positions, axis=1, keepdims=True)
    off = np.degrees(np.arccos(np.clip((part.normals * want).sum(axis=1), -1, 1)))
    assert off.max() < 1e-4  # (degrees: float rounding near arccos(1))


def test_a_cylinder_is_exact_on_its_side():
    n = 16
    a = np.arange(n) * 2 * np.pi / n
    v = b"".join(b"v %r %r %r\n" % (float(np.cos(t)), float(y), float(np.sin(t))) for y in (0, 1) for t in a)
    sides = b"".join(b"f %d %d %d %d\n" % (k + 1, (k + 1) % n + 1, (k + 1) % n + 1 + n, k + 1 + n) for k in range(n))
    model = parse_obj(v + b"s 1\n" + sides)
    smooth_normals(model)
    (part,) = model.parts
    radial = part.positions * np.array([1, 0, 1])
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.abs((part.normals * radial).sum(axis=1)), -1, 1))).max() < 1e-4


def test_no_corner_is_left_without_a_normal():
    """A zero-length vn from the file and a face of no area (alone in its group) get a normal."""
    data = (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 2 2\nvn 0 0 0\nvn 0 0 1\n"
            b"f 1//1 2//2 3//2\n")
    model = parse_obj(data)
    smooth_normals(model)
    (part,) = model.parts
    assert np.allclose(part.normals, [(0, 0, 1)] * 3)
    flat = parse_obj(b"v 0 0 0\nv 1 0 0\nv 2 0 0\ns 1\nf 1 2 3\n")  # (collinear: no area)
    smooth_normals(flat)
    assert (np.abs(flat.parts[0].normals).sum(axis=1) > 0).all()
