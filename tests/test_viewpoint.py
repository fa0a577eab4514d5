"""The view a preview opens with (geometry/viewpoint.py) and the shader ball (issue 25: a
three-quarter default view for every mesh, a shader-ball preview mesh)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from helpers import CORPUS
from mtlstudio.geometry import viewpoint
from mtlstudio.geometry.meshes import ball


def _quad(corners):
    return np.asarray(corners, np.float64), np.array([[0, 1, 2], [0, 2, 3]])


def _model(quads):
    pos, tris, n = [], [], 0
    for q in quads:
        p, t = _quad(q)
        pos.append(p)
        tris.append(t + n)
        n += len(p)
    return np.vstack(pos), np.vstack(tris)


FLOOR = [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)]
CEILING = [(-1, 1, -1), (-1, 1, 1), (1, 1, 1), (1, 1, -1)]
BACK_AT_PLUS_Z = [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
WALL_AT_MINUS_Z = [(-1, -1, -1), (-1, 1, -1), (1, 1, -1), (1, -1, -1)]
LEFT = [(-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1)]
RIGHT = [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)]


def test_a_room_open_at_the_back_is_seen_through_its_opening():
    """A Cornell box as its makers wrote it: the wall at +Z, open at -Z (our own five quads)."""
    pos, tris = _model([FLOOR, CEILING, BACK_AT_PLUS_Z, LEFT, RIGHT])
    assert viewpoint.coverage(pos, tris, 2, 1.0) == 1.0 and viewpoint.coverage(pos, tris, 2, -1.0) == 0.0
    assert viewpoint.default_view(pos, tris) == (180.0, 0.0)


def test_a_room_open_at_a_side_is_seen_through_that_side():
    pos, tris = _model([FLOOR, CEILING, BACK_AT_PLUS_Z, WALL_AT_MINUS_Z, LEFT])
    assert viewpoint.default_view(pos, tris) == (90.0, 0.0)  # (through +X)


@pytest.mark.parametrize("quads", [[FLOOR, CEILING, BACK_AT_PLUS_Z, WALL_AT_MINUS_Z, LEFT, RIGHT],  # closed
                                   [FLOOR, CEILING, WALL_AT_MINUS_Z, LEFT, RIGHT],  # open at the front
                                   [FLOOR]])  # a ground plane
def test_closed_open_fronted_and_flat_models_get_the_three_quarter_view(quads):
    pos, tris = _model(quads)
    assert viewpoint.default_view(pos, tris) == viewpoint.THREE_QUARTER_ANGLES


def test_a_model_that_never_flips():
    """A Y-up model with no walls (a cone of triangles) opens three-quarter, never turned."""
    k = np.arange(16)
    rim = np.stack([np.cos(2 * np.pi * k / 16), np.zeros(16), np.sin(2 * np.pi * k / 16)], axis=1)
    pos = np.vstack([rim, [[0.0, 1.5, 0.0]]])
    tris = np.stack([k, (k + 1) % 16, np.full(16, 16)], axis=1)
    assert viewpoint.default_view(pos, tris) == viewpoint.THREE_QUARTER_ANGLES
    assert viewpoint.default_view(None, None) == viewpoint.THREE_QUARTER_ANGLES


CORNELL = os.path.join(CORPUS, "tinyobjloader", "cornell_box", "cornell_box.obj")


@pytest.mark.skipif(not os.path.exists(CORNELL), reason="the public corpus (../shared/corpus) is not here")
def test_the_corpus_cornell_box_opens_looking_into_the_box():
    """It opened from behind (its back wall toward the camera); the editor now looks in."""
    from mtlstudio.app.state import AppState

    st = AppState.open(CORNELL)
    assert (st.view.yaw, st.view.pitch) == (180.0, 0.0)


def test_the_shader_ball_is_a_closed_outward_mesh_in_the_unit_sphere():
    m = ball()
    assert np.linalg.norm(m.positions, axis=1).max() == pytest.approx(1.0)
    assert np.abs(np.linalg.norm(m.normals, axis=1) - 1.0).max() < 1e-9
    p = m.positions[m.indices]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert (np.einsum("ij,ij->i", fn, m.normals[m.indices].sum(axis=1)) > 0).all()  # counter-clockwise outside
    assert np.isfinite(m.tangents).all() and np.isfinite(m.uvs).all()
    assert 0.0 <= m.uvs.min() and m.uvs.max() <= 1.0
    lo, hi = m.positions.min(0), m.positions.max(0)
    assert hi[1] == pytest.approx(-lo[1])  # (centred)


def test_the_shader_ball_renders_as_the_float64_reference_draws_it():
    """The new mesh through both renderers (a textured material and a glossy one), no NaN."""
    from helpers import STUDIO
    from mtlstudio.mtl.document import parse
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.preview.gpu import GLRenderer
    from mtlstudio.preview.pipeline import prepare_material
    from mtlstudio.preview.reference import ReferenceRenderer
    from mtlstudio.preview.scene import DEFAULT_LIGHTS, Scene, Settings
    from mtlstudio.preview.textures import TextureLoader

    doc = parse(open(STUDIO, "rb").read())
    loader = TextureLoader(FileResolver(os.path.dirname(STUDIO)))
    mesh, s = ball(48), Settings(size=96, filtering="bilinear")
    gpu, ref = GLRenderer(), ReferenceRenderer()
    for name in ("checker_wood", "glossy_plastic"):
        pm = prepare_material(doc.material(name))[0]
        a = gpu.render(pm, Scene(DEFAULT_LIGHTS), mesh, s, loader)
        b = ref.render(pm, Scene(DEFAULT_LIGHTS), mesh, s, loader)
        assert np.isfinite(a).all() and np.isfinite(b).all()
        inner = (a[..., 3] > 0) & (b[..., 3] > 0)
        assert inner.mean() > 0.2 and abs((a[..., 3] > 0).mean() - (b[..., 3] > 0).mean()) < 0.01
        d = np.abs(a - b)[..., :3].max(axis=-1)[inner]
        assert np.percentile(d, 99) <= 0.03, name
