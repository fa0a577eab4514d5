"""Click on the model to select its material (issue 25 wishlist): the part picked at a pixel is
the part the GPU drew there."""

from __future__ import annotations

import os

import numpy as np
import pytest

from helpers import SAMPLES
from mtlstudio.app.picking import part_under
from mtlstudio.mtl.document import parse
from mtlstudio.preview.pipeline import prepare_material
from mtlstudio.preview.scene import Camera, Scene, Settings

COLOURS = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 0.0), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0)]


def _flat_materials(n):
    text = "".join(f"newmtl m{i}\nKd {r} {g} {b}\nillum 0\n" for i, (r, g, b) in enumerate(COLOURS[:n]))
    doc = parse(text.encode())
    return [prepare_material(doc.material(f"m{i}"))[0] for i in range(n)]


@pytest.mark.parametrize("camera", [Camera((0.0, 0.0, 3.0)), Camera((1.8, 1.2, 2.0)), Camera((-2.5, 0.8, -1.2))])
def test_the_part_picked_is_the_part_drawn_there(camera):
    from mtlstudio.app.models import parts
    from mtlstudio.preview.gpu import GLRenderer

    model = parts(os.path.join(SAMPLES, "studio_scene.obj"))
    assert len(model) >= 3
    mats = _flat_materials(len(model))
    size = 96
    img = GLRenderer().render_parts([(pm, mesh) for pm, (_, mesh) in zip(mats, model)],
                                    Scene((), (0.0, 0.0, 0.0), camera), Settings(size=size, msaa=1))
    rng = np.random.default_rng(7)
    checked = 0
    for x, y in rng.integers(2, size - 2, (1200, 2)):
        px = img[y, x]
        picked = part_under(model, camera, size, x + 0.5, y + 0.5)
        if px[3] == 0:
            assert picked is None or _edge(img, x, y), (x, y)
            continue
        drawn = int(np.argmin([np.abs(px[:3] - c).sum() for c in COLOURS[:len(model)]]))
        if not _edge(img, x, y):  # (a pixel on an outline may go either way)
            assert picked == drawn, (x, y)
            checked += 1
    assert checked > 60


def _edge(img, x, y):
    block = img[y - 1:y + 2, x - 1:x + 2].reshape(-1, 4)
    return len({tuple(np.round(p, 2)) for p in block}) > 1


def test_nothing_is_picked_off_the_model():
    from mtlstudio.geometry.meshes import sphere

    assert part_under([("a", sphere(16, 8))], Camera(), 100, 2, 2) is None
    assert part_under([("a", sphere(16, 8))], Camera(), 100, 50, 50) == 0
