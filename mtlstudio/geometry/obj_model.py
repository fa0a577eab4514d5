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
    # (t,) the smoothing group in force at each triangle (the ``s`` statement): 0 where none, or
    # ``s off`` / ``s 0`` (flat), else a number > 0 per group name; None: every triangle is 0
    smoothing: np.ndarray | None = None
    # (3t,) True where a corner has a vt (uvs is 0 0 where not), None: every corner has one
    uv_known: np.ndarray | None = None


@dataclass
class ObjModel:
    mtllibs: list[str]
    parts: list[ObjPart]
    vertices: np.ndarray  # (n, 3): every v of the file
    warnings: list[tuple[int, str]]  # (line, message)
    objects: list[str] = field(default_factory=list)  # o / g names in order
    kinds: list[str] = field(default_factory=list)  # "o" or "g" for each of ``objects``

    def object_of_group(self) -> list[int]:
        """For each of ``objects``, the ``o`` it belongs to: itself for an ``o``, the last ``o``
        above it for a ``g`` (-1: none), so that ``triangle_group`` also says each triangle's object."""
        out, last = [], -1
        for i, kind in enumerate(self.kinds):
            last = i if kind == "o" else last
            out.append(last)
        return out


class Irregular(Exception):
    """The fast path met something it does not handle; the careful parser takes over."""


def smoothing_id(arg: str, ids: dict) -> int:
    """The number of an ``s`` statement's group: 0 for none (``s``, ``s off``, ``s 0``), else one
    number > 0 per distinct name, counted in ``ids``."""
    arg = arg.split("#", 1)[0].strip()
    if arg in ("", "off", "0"):
        return 0
    return ids.setdefault(arg, len(ids) + 1)


def smooth_normals(model: ObjModel) -> None:
    """Fill missing normals by the OBJ's smoothing groups: a triangle in no group (no ``s``, or
    ``s off`` / ``s 0``) gets its face normal (flat), a triangle in group N the area-weighted
    normal of the triangles of group N that share its vertex, across parts (materials)."""
    if all(part.normals is not None for part in model.parts):
        return
    big = max(float(np.abs(part.positions).max(initial=0.0)) for part in model.parts)
    # one uniform scale for every part (the area weights stay comparable): 1e300 coordinates would
    # overflow in the cross products, and the normals' directions do not change with it
    k = 2.0 ** -int(np.frexp(big)[1]) if big > 1e150 else 1.0
    todo = [part for part in model.parts if part.normals is None]
    face = _face_normals(np.concatenate([part.positions for part in todo]), k)  # (one cross product for all)
    group = np.concatenate([np.repeat(_smoothing(part), 3) for part in todo])
    normals = _unit(face)  # flat: the face normal
    if group.any():
        # one key per (vertex, group): corners of one group meeting at a vertex share a normal
        vertex = np.concatenate([part.position_index for part in todo]).astype(np.int64)
        key = vertex * (int(group.max()) + 1) + group
        uniq, inverse = unique_inverse(key)
        acc = np.stack([np.bincount(inverse, face[:, j], minlength=len(uniq)) for j in range(3)], axis=1)
        smooth = np.take(_unit(acc), inverse, axis=0)
        normals = np.where((group > 0)[:, None], smooth, normals)
    at = 0
    for part in todo:
        part.normals, at = normals[at:at + len(part.position_index)], at + len(part.position_index)


def unique_inverse(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(x, return_inverse=True)`` for a 1-D integer array, without ``np.unique``, whose
    first call imports ``numpy.ma`` (a share of a short conversion's start-up; docs/benchmarks.md)."""
    order = np.argsort(x, kind="stable")
    xs = x[order]
    new = np.ones(len(xs), bool)
    new[1:] = xs[1:] != xs[:-1]
    inverse = np.empty(len(x), np.intp)
    inverse[order] = np.cumsum(new) - 1
    return xs[new], inverse


def sorted_unique_index(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(xs, return_index=True)`` for a sorted 1-D array (see ``unique_inverse``)."""
    first = np.ones(len(xs), bool)
    first[1:] = xs[1:] != xs[:-1]
    starts = np.flatnonzero(first)
    return xs[starts], starts


def _smoothing(part: ObjPart) -> np.ndarray:
    t = len(part.position_index) // 3
    return np.zeros(t, np.int64) if part.smoothing is None else np.asarray(part.smoothing, np.int64)


def _face_normals(positions: np.ndarray, k: float) -> np.ndarray:
    """Each corner's (unnormalised, area-weighted) face normal, for triangles' corners (3 a row)."""
    p = positions.reshape(-1, 3, 3) * k
    return np.repeat(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), 3, axis=0)


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` made unit length (zero rows stay zero); column by column (numpy's reductions
    and broadcasts over rows of three are slower: docs/benchmarks.md), the same numbers as
    ``np.linalg.norm``."""
    x, y, z = (np.ascontiguousarray(v[:, j]) for j in range(3))
    ln = np.sqrt(x * x + y * y + z * z)
    ok = ln > 0
    return np.ascontiguousarray(np.stack([np.divide(c, ln, out=np.zeros_like(c), where=ok) for c in (x, y, z)]).T)
