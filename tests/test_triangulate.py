"""Concave and non-planar polygons are drawn as themselves (geometry/triangulate.py): ear-clipped
where the fan would leave the polygon, the fan kept for convex faces; in every preview."""

from __future__ import annotations

import numpy as np
import pytest

from mtlstudio.geometry.model import load_model
from mtlstudio.geometry.triangulate import triangles


def _area(p, idx) -> float:
    t = p[idx]
    return float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum() / 2)


def _obj(corners) -> bytes:
    vs = b"".join(b"v %r %r %r\n" % tuple(map(float, c)) for c in corners)
    return vs + b"f " + b" ".join(b"%d" % (k + 1) for k in range(len(corners))) + b"\n"


def _star(n: int, z=None) -> np.ndarray:
    """A star of n points (2n corners): concave at every inner corner."""
    a = np.arange(2 * n) * np.pi / n
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, 0.4)
    zz = np.zeros(2 * n) if z is None else z
    return np.stack([r * np.cos(a), r * np.sin(a), zz], axis=1)


def _true_area(p) -> float:
    x, y = p[:, 0], p[:, 1]
    return abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) / 2


@pytest.mark.parametrize("corners", [
    [(2, 2, 0), (1, 1, 0), (0, 2, 0), (0, 0, 0), (2, 0, 0)],  # an arrow, from a corner the fan fails at
    [(3, 1, 0), (1, 1, 0), (1, 3, 0), (0, 3, 0), (0, 0, 0), (3, 0, 0)],  # an L, likewise
    list(_star(33)),  # a 66-corner face, as LightWave writes one
])
def test_a_concave_face_covers_its_own_area_and_no_more(tmp_path, corners):
    p = np.asarray(corners, float)
    path = tmp_path / "c.obj"
    path.write_bytes(_obj(p))
    ((_, mesh),) = load_model(str(path), fit=False).parts
    assert len(mesh.indices) == len(p) - 2
    assert _area(mesh.positions, mesh.indices) == pytest.approx(_true_area(p), rel=1e-9)
    fan = np.arange(3 * (len(p) - 2)).reshape(-1, 3)
    assert _area(mesh.positions, fan) > _true_area(p) * 1.01  # (the fan covered more: the bug)
    n = np.cross(mesh.positions[mesh.indices[:, 1]] - mesh.positions[mesh.indices[:, 0]],
                 mesh.positions[mesh.indices[:, 2]] - mesh.positions[mesh.indices[:, 0]])
    assert (n[:, 2] > -1e-12).all()  # none inverted: every triangle faces the way the face does


def test_convex_faces_keep_their_fan_and_a_clockwise_face_its_winding():
    quad = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], float)
    pos = quad[[0, 1, 2, 0, 2, 3]]
    idx, done = triangles(pos, np.array([True, False]))
    assert done == 0 and idx.tolist() == [[0, 1, 2], [3, 4, 5]]
    arrow = np.array([(0, 0, 0), (0, 2, 0), (1, 1, 0), (2, 2, 0), (2, 0, 0)], float)  # clockwise, concave
    rows = [0, 1, 2, 0, 2, 3, 0, 3, 4]
    idx, done = triangles(arrow[rows], np.array([True, False, False]))
    t = arrow[rows][idx]
    assert done == 1 and (np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])[:, 2] < 0).all()  # still clockwise


def test_a_non_planar_face_is_flattened_along_its_normal(tmp_path):
    p = _star(8, z=0.05 * np.cos(np.arange(16)))  # a little warped
    path = tmp_path / "w.obj"
    path.write_bytes(_obj(p))
    ((_, mesh),) = load_model(str(path), fit=False).parts
    t = mesh.positions[mesh.indices]
    nz = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])[:, 2]
    assert (nz > 0).all() and nz.sum() / 2 == pytest.approx(_true_area(p), rel=1e-9)  # seen from above: exact


def test_render_mesh_and_the_usd_export_see_the_same_polygon(tmp_path):
    """The preview ear-clips; the OBJ reader's fan (which the USD export puts back into polygons)
    is unchanged: the USD mesh is still one 5-corner face."""
    from pxr import Usd, UsdGeom

    from mtlstudio.batch.convert import Task, convert_one
    from mtlstudio.geometry.model import load_obj

    path = tmp_path / "a.obj"
    path.write_bytes(_obj([(0, 0, 0), (2, 0, 0), (2, 2, 0), (1, 1, 0), (0, 2, 0)]))
    mesh = load_obj(str(path), fit=False)
    assert _area(mesh.positions, mesh.indices) == pytest.approx(3.0)
    assert convert_one(Task.of(str(path), str(tmp_path / "a.usda"))).ok
    stage = Usd.Stage.Open(str(tmp_path / "a.usda"))
    (m,) = [UsdGeom.Mesh(p) for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    assert list(m.GetFaceVertexCountsAttr().Get()) == [5]
