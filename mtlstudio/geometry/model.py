"""An OBJ model with its own materials, ready for the renderer."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from mtlstudio.geometry.obj import parse_obj, smooth_normals
from mtlstudio.geometry.meshes import Mesh, cube, plane, sphere
from mtlstudio.geometry.triangulate import triangles


@dataclass
class Model:
    parts: list[tuple[str | None, Mesh]]  # (usemtl name, mesh)
    mtllibs: list[str]
    warnings: list[str]


def _tame(model) -> None:
    """Keep every number the renderer meets finite in float32: a model with coordinates of 1e300
    is scaled by a power of two (exact) to about 1 first, and huge normals from the file are made
    unit length (1e300-long ones would overflow when cast; the shaders normalise the others)."""
    big = max((float(np.abs(p.positions).max(initial=0.0)) for p in model.parts), default=0.0)
    if big > 1e15:
        k = 2.0 ** -np.frexp(big)[1]
        model.vertices = model.vertices * k
        for p in model.parts:
            p.positions = p.positions * k
    for p in model.parts:
        if p.normals is not None and float(np.abs(p.normals).max(initial=0.0)) > 1e15:
            n = p.normals / np.maximum(np.abs(p.normals).max(axis=1, keepdims=True), 1e-300)
            ln = np.linalg.norm(n, axis=1, keepdims=True)
            p.normals = np.divide(n, ln, out=np.zeros_like(n), where=ln > 0)


def load_model(path: str, *, fit: bool = True, data: bytes | None = None) -> Model:
    """Read an OBJ file (or its ``data``, already read) into one mesh per material; with ``fit``,
    centre the whole model and scale it into the unit sphere (so the default camera frames it).
    Raises ``ObjError``."""
    if data is None:
        from mtlstudio.mtl.resolver import read_input

        data = read_input(path)
    model = parse_obj(data)
    _tame(model)
    smooth_normals(model)
    warnings = [f"line {ln}: {msg}" if ln else msg for ln, msg in model.warnings]
    parts = []
    if model.parts:
        used = np.zeros(len(model.vertices), bool)  # the vertices the faces use, each once
        for p in model.parts:
            used[p.position_index] = True
        allpos = model.vertices[used]
        lo, hi = allpos.min(axis=0), allpos.max(axis=0)
        centre = (lo + hi) / 2 if fit else np.zeros(3)
        radius = float(np.linalg.norm(allpos - centre, axis=1).max()) if fit else 1.0
        radius = radius if radius > 0 else 1.0
        for p in model.parts:
            pos = (p.positions - centre) / radius
            uvs = p.uvs if p.uvs is not None else np.zeros((len(pos), 2))
            idx, _ = triangles(pos, p.face_start)  # (concave faces ear-clipped, not fanned)
            parts.append((p.material, Mesh(pos, p.normals, uvs, None, idx,
                                           f"{os.path.basename(path)}:{p.material}")))
    return Model(parts, model.mtllibs, warnings)


def load_obj(path: str, *, fit: bool = True) -> Mesh:
    """Read an OBJ file (all its objects and materials as one mesh) with mtlstudio's OBJ reader;
    with ``fit``, centre it and scale it into the unit sphere.  Raises ``ObjError``."""
    parts = [m for _, m in load_model(path, fit=fit).parts]
    if not parts:
        raise ValueError(f"{path}: the OBJ has no faces")
    pos = np.vstack([m.positions for m in parts])
    offsets = np.cumsum([0] + [len(m.positions) for m in parts[:-1]])
    return Mesh(pos, np.vstack([m.normals for m in parts]), np.vstack([m.uvs for m in parts]), None,
                np.vstack([m.indices + k for m, k in zip(parts, offsets)]), path)


def builtin(name: str) -> Mesh:
    try:
        return {"sphere": sphere, "cube": cube, "plane": plane}[name]()
    except KeyError:
        raise ValueError(f"unknown mesh '{name}': sphere, cube, plane or a path to an .obj") from None


def get_mesh(spec: str) -> Mesh:
    if spec in ("sphere", "cube", "plane"):
        return builtin(spec)
    return load_obj(spec)
