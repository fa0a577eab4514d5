"""The models the editor previews on, read once: an OBJ's parts or a USD asset's meshes, fitted
to the unit sphere, the view each opens with (``geometry.viewpoint``), and the material each
part is drawn with.  The viewport draws the parts; the state frames the camera from the same
reading (a few models kept, newest last)."""

from __future__ import annotations

import os
from functools import lru_cache

KEEP = 4  # models kept read


def parts(path: str, up: str = "Y") -> list:
    """``[(material name, Mesh)]``: an OBJ's ``usemtl`` names or a USD asset's bound materials,
    fitted to the unit sphere; a Z-up model (``up="Z"``) turned so its +Z points up the screen.
    Read again when the file changes."""
    return _parts(os.path.abspath(path), up.upper(), _stamp(path))


def default_view(path: str, up: str = "Y") -> tuple[float, float]:
    """``(yaw, pitch)`` the model opens with (three-quarter, or into an open room or box)."""
    return _view(os.path.abspath(path), up.upper(), _stamp(path))


def dimmed(pm):
    """A ``PreviewMaterial`` at a third of its brightness, unlit colours included (for highlighting)."""
    from dataclasses import replace

    def third(c):
        return tuple(x / 3.0 for x in c)

    return replace(pm, Ka=third(pm.Ka), Kd=third(pm.Kd), Ks=third(pm.Ks), Ke=third(pm.Ke))


def materials_for(state, parts) -> list:
    """The viewport's ``(PreviewMaterial, Mesh)`` list for an OBJ read as ``[(usemtl name, Mesh)]``:
    each part with its own material from the library as edited (the first of a repeated name;
    the default material where the library has none), or, with ``own_materials`` off, every
    part with the selected material."""
    from mtlstudio.preview.material import PreviewMaterial
    from mtlstudio.preview.pipeline import prepare_material

    if not state.view.own_materials and state.material is not None:
        pm = prepare_material(state.material)[0]
        return [(pm, mesh) for _, mesh in parts]
    by_name: dict = {}
    for m in state.materials:
        by_name.setdefault(m.name, m)
    previews: dict = {}
    out = []
    selected = state.material.name if state.material is not None else None
    for name, mesh in parts:
        m = by_name.get(name)
        pm = PreviewMaterial() if m is None else previews.get(name)
        if pm is None:
            pm = previews[name] = prepare_material(m)[0]
        if state.view.highlight and name != selected:
            pm = dimmed(pm)  # (the selected material's parts stand out)
        out.append((pm, mesh))
    return out


def _stamp(path: str):
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_mtime_ns, st.st_size


@lru_cache(maxsize=KEEP)
def _parts(path: str, up: str, stamp) -> list:
    from mtlstudio import kinds

    if kinds.kind_of(path) == kinds.USD:
        from mtlstudio.usd.asset import load_asset
        from mtlstudio.usd.composition import check_composition

        check_composition(path)
        return [(surf.name, mesh) for surf, mesh in load_asset(path, scratch=None, up=up.lower(), lights=False).parts]
    from mtlstudio.geometry.model import load_model

    return load_model(path, up=up.lower()).parts


@lru_cache(maxsize=KEEP)
def _view(path: str, up: str, stamp) -> tuple[float, float]:
    import numpy as np

    from mtlstudio.geometry import viewpoint

    meshes = [mesh for _, mesh in _parts(path, up, stamp)]
    if not meshes:
        return viewpoint.default_view(None, None)
    offsets = np.cumsum([0] + [len(m.positions) for m in meshes[:-1]])
    positions = np.vstack([m.positions for m in meshes])
    triangles = np.vstack([m.indices + o for m, o in zip(meshes, offsets)])
    return viewpoint.default_view(positions, triangles)


__all__ = ["default_view", "dimmed", "materials_for", "parts"]
