"""What the OBJ reader gives: plain numpy data, one part per material (see ``obj.py``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class ObjError(ValueError):
    def __init__(self, line: int, col: int, message: str):
        super().__init__(f"{line}:{col}: {message}")
        self.line, self.col, self.message = line, col, message


@dataclass
class ObjPart:
    """The triangles of one material, unindexed corners (3 per triangle)."""

    material: str | None  # the usemtl name (None before any usemtl)
    positions: np.ndarray  # (3t, 3)
    uvs: np.ndarray | None  # (3t, 2), or None when no corner has one
    normals: np.ndarray | None  # (3t, 3), or None when no corner has one
    position_index: np.ndarray  # (3t,) index into the file's vertex list (for smooth normals)
    groups: list[str] = field(default_factory=list)  # o / g names that contributed
    triangle_group: np.ndarray | None = None  # (t,) index into ObjModel.objects of each triangle, -1: none
    # (t,) True where a triangle is the first of its face's fan: a face of n corners is n - 2 triangles
    # in a row, (0 1 2) (0 2 3) ..., so the faces can be put together again (USD keeps polygons)
    face_start: np.ndarray | None = None


@dataclass
class ObjModel:
    mtllibs: list[str]
    parts: list[ObjPart]
    vertices: np.ndarray  # (n, 3): every v of the file
    warnings: list[tuple[int, str]]  # (line, message)
    objects: list[str] = field(default_factory=list)  # o / g names in order


class Irregular(Exception):
    """The fast path met something it does not handle; the careful parser takes over."""


def smooth_normals(model: ObjModel) -> None:
    """Fill missing normals with area-weighted vertex normals shared across parts."""
    if all(part.normals is not None for part in model.parts):
        return
    acc = np.zeros_like(model.vertices)
    n = len(model.vertices)
    big = max(float(np.abs(part.positions).max(initial=0.0)) for part in model.parts)
    # one uniform scale for every part (the area weights stay comparable): 1e300 coordinates would
    # overflow in the cross products, and the normals' directions do not change with it
    k = 2.0 ** -int(np.frexp(big)[1]) if big > 1e150 else 1.0
    for part in model.parts:
        if part.normals is not None:
            continue
        p = part.positions.reshape(-1, 3, 3) * k
        fn = np.repeat(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), 3, axis=0)
        acc += np.stack([np.bincount(part.position_index, fn[:, j], minlength=n) for j in range(3)], axis=1)
    ln = np.linalg.norm(acc, axis=1, keepdims=True)
    unit = np.divide(acc, ln, out=np.zeros_like(acc), where=ln > 0)
    for part in model.parts:
        if part.normals is None:
            part.normals = unit[part.position_index]
