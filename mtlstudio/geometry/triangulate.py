"""Polygons into triangles for the previews, right for concave and non-planar faces.

The OBJ readers keep each face as its fan, (0 1 2) (0 2 3) ..., in file order (``ObjPart.face_start``
marks each face's first triangle): the USD export puts the polygons together again from it.  A fan
is right only for a convex polygon; a concave one (a 66-corner LightWave face, an L-shaped floor)
gets triangles outside it, some inverted.  ``triangles`` keeps the fan where the face is convex (the
fast path: every triangle and quad of an ordinary file) and ear-clips the others with
``mapbox_earcut`` (the C++ earcut.hpp of Mapbox, as trimesh uses it) in the face's own plane
(its Newell normal: a non-planar face is flattened along it).
"""

from __future__ import annotations

import numpy as np


def newell(p: np.ndarray) -> np.ndarray:
    """The Newell normal of polygons ``p`` (..., n, 3): its length is twice the area."""
    q = np.roll(p, -1, axis=-2)
    return np.stack([((p[..., 1] - q[..., 1]) * (p[..., 2] + q[..., 2])).sum(-1),
                     ((p[..., 2] - q[..., 2]) * (p[..., 0] + q[..., 0])).sum(-1),
                     ((p[..., 0] - q[..., 0]) * (p[..., 1] + q[..., 1])).sum(-1)], axis=-1)


def _convex(p: np.ndarray) -> np.ndarray:
    """Whether each polygon of ``p`` (f, n, 3) turns the same way at every corner (about its normal)."""
    nrm = newell(p)
    e = np.roll(p, -1, axis=1) - p
    turn = np.einsum("fkj,fj->fk", np.cross(e, np.roll(e, -1, axis=1)), nrm)
    scale = np.maximum(np.abs(turn).max(axis=1, keepdims=True), 1e-300)
    return (turn >= -1e-9 * scale).all(axis=1)


def polygons(face_start: np.ndarray | None, t: int):
    """The faces of a part of ``t`` fan triangles, by size: ``[(n, first triangles (f,), corner rows
    (f, n))]``, each face's polygon corners 0..n-1 as rows of the part's corner arrays."""
    if face_start is None or face_start.all():
        return [(3, np.arange(t), np.arange(3 * t).reshape(-1, 3))] if t else []
    starts = np.flatnonzero(face_start)
    sizes = np.diff(np.r_[starts, t]) + 2
    out = []
    for n in np.unique(sizes).tolist():
        firsts = starts[sizes == n]
        out.append((n, firsts, firsts[:, None] * 3 + _corner_rows(0, n)[None, :]))
    return out


def _corner_rows(t0: int, n: int) -> np.ndarray:
    """The corner rows of a face's polygon corners 0..n-1 in its fan's triangles (starting at t0)."""
    rows = np.empty(n, np.int64)
    rows[0], rows[1] = 3 * t0, 3 * t0 + 1
    rows[2:] = 3 * (t0 + np.arange(n - 2)) + 2
    return rows


def _earcut(p: np.ndarray) -> np.ndarray | None:
    """Triangles (n-2, 3) of polygon corners for one polygon (n, 3), or None where earcut fails."""
    import mapbox_earcut

    nrm = newell(p)
    axis = int(np.argmax(np.abs(nrm)))
    if not np.isfinite(nrm).all() or nrm[axis] == 0.0:
        return None
    uv = np.delete(p, axis, axis=1)  # (along the dominant axis of the normal: the largest projection)
    tri = np.asarray(mapbox_earcut.triangulate_float64(np.ascontiguousarray(uv, np.float64),
                                                       np.array([len(p)], np.uint32)), np.int64)
    if len(tri) != 3 * (len(p) - 2):
        return None  # (self-intersecting or degenerate: the fan is as good as anything)
    tri = tri.reshape(-1, 3)
    t = p[tri]
    backwards = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]) @ nrm < 0
    tri[backwards] = tri[backwards][:, ::-1]  # (each triangle wound as the face is: the file's winding)
    return tri


def triangles(positions: np.ndarray, face_start: np.ndarray | None) -> tuple[np.ndarray, int]:
    """``(index, faces re-triangulated)``: the (t, 3) corner rows of each triangle of a part whose
    corners are ``positions`` (3t, 3) in fans (``face_start``: the first triangle of each face), with
    every concave face ear-clipped instead of fanned."""
    t = len(positions) // 3
    idx = np.arange(3 * t, dtype=np.int64).reshape(-1, 3)
    if face_start is None or t == 0 or face_start.all():
        return idx, 0  # (triangles only)
    done = 0
    for n, firsts, rows in polygons(face_start, t):
        if n == 3:
            continue
        for t0 in firsts[~_convex(positions[rows])].tolist():
            corner = _corner_rows(t0, n)
            tri = _earcut(positions[corner])
            if tri is not None:
                idx[t0:t0 + n - 2] = corner[tri]
                done += 1
    return idx, done
