"""Normals of an OBJ's smoothing groups, weighted by each polygon's corner angle.

A face's fan has two or more triangles at some of its corners: summing the triangles' normals
counts a quad twice at two of its four corners (a cube in one smoothing group came out 19.5°
off at every corner, a cylinder 7.9°). Here each polygon counts once at each of its corners, its
unit normal (Newell's, right for non-planar faces) weighted by its interior angle there (as
Blender's importer weighs them: a cube's corner normal is (1, 1, 1) / √3 exactly)."""

from __future__ import annotations

import numpy as np

from mtlstudio.geometry.obj_model import unique_inverse, unit_rows
from mtlstudio.geometry.triangulate import newell, polygons


def smooth_normals(model) -> None:
    """Fill missing normals by the OBJ's smoothing groups: a face in no group (no ``s``, or
    ``s off`` / ``s 0``) gets its face normal (flat), a face in group N at each corner the normal of
    the faces of group N that share the vertex, across parts (materials), each face weighted by its
    polygon's angle at that corner (not per fan triangle: a cube in one group is exact at every
    corner).  No corner is left without a normal: a zero-length ``vn`` from the file, or a
    zero-area face, gets its face's normal, else +Z."""
    for part in model.parts:
        if part.normals is not None:
            fill_zero(part)  # (a vn of length 0 in the file)
    if all(part.normals is not None for part in model.parts):
        return
    big = max(float(np.abs(part.positions).max(initial=0.0)) for part in model.parts)
    # one uniform scale for every part: 1e300 coordinates would overflow in the cross products, and
    # the normals' directions do not change with it
    k = 2.0 ** -int(np.frexp(big)[1]) if big > 1e150 else 1.0
    todo = [part for part in model.parts if part.normals is None]
    face = _face_normals(np.concatenate([part.positions for part in todo]), k)  # (one cross product for all)
    group = np.concatenate([np.repeat(_smoothing(part), 3) for part in todo])
    normals = unit_rows(face)  # flat: the face normal
    if group.any():
        smooth = angle_weighted(todo, group, k)
        normals = np.where(((group > 0) & smooth.any(axis=1))[:, None], smooth, normals)
    normals[~normals.any(axis=1)] = (0.0, 0.0, 1.0)  # (a face of no area, alone in its group)
    at = 0
    for part in todo:
        part.normals, at = normals[at:at + len(part.position_index)], at + len(part.position_index)


def _smoothing(part) -> np.ndarray:
    t = len(part.position_index) // 3
    return np.zeros(t, np.int64) if part.smoothing is None else np.asarray(part.smoothing, np.int64)


def _face_normals(positions: np.ndarray, k: float) -> np.ndarray:
    """Each corner's (unnormalised, area-weighted) face normal, for triangles' corners (3 a row)."""
    p = positions.reshape(-1, 3, 3) * k
    return np.repeat(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), 3, axis=0)


def _weighted(p: np.ndarray) -> np.ndarray:
    """Each corner's share of polygons ``p`` (f, n, 3): the polygon's unit normal times its
    interior angle at the corner (f, n, 3)."""
    a = np.roll(p, 1, axis=1) - p
    b = np.roll(p, -1, axis=1) - p
    angle = np.arctan2(np.sqrt((np.cross(a, b) ** 2).sum(-1)), (a * b).sum(-1))
    return angle[..., None] * unit_rows(newell(p))[:, None, :]


def angle_weighted(parts, group: np.ndarray, k: float) -> np.ndarray:
    """The smooth normal at every corner row of ``parts`` (their rows one after another; ``group``:
    each row's smoothing group, 0 for none, where the result is 0): unit, or 0 where the faces
    around the vertex have no area."""
    positions = np.concatenate([part.positions for part in parts]) * k
    vertex = np.concatenate([part.position_index for part in parts]).astype(np.int64)
    key_rows = vertex * (int(group.max()) + 1) + group
    keys, shares, at = [], [], 0
    for part in parts:
        t = len(part.position_index) // 3
        for _, _, rows in polygons(part.face_start, t):
            rows = rows + at
            keys.append(key_rows[rows].reshape(-1))
            shares.append(_weighted(positions[rows]).reshape(-1, 3))
        at += 3 * t
    uniq, inverse = unique_inverse(np.concatenate([key_rows, *keys]))
    share = np.concatenate(shares)
    of = inverse[len(key_rows):]
    acc = np.stack([np.bincount(of, share[:, j], minlength=len(uniq)) for j in range(3)], axis=1)
    return np.where((group > 0)[:, None], unit_rows(acc)[inverse[:len(key_rows)]], 0.0)


def fill_zero(part) -> None:
    """A ``vn`` of length 0 (or not finite) in the file: that corner gets its triangle's normal
    (+Z where the triangle has no area), never (0, 0, 0)."""
    n = part.normals
    bad = ~(np.isfinite(n).all(axis=1) & (np.abs(n).sum(axis=1) > 0))
    if not bad.any():
        return
    p = part.positions.reshape(-1, 3, 3)
    face = np.repeat(unit_rows(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])), 3, axis=0)
    face[~face.any(axis=1)] = (0.0, 0.0, 1.0)
    part.normals = np.where(bad[:, None], face, n)
