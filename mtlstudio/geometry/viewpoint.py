"""Where a preview looks at a model from, by default.

Built-in meshes and most models are seen from a three-quarter view above the front (+Z, the
side OBJ exporters put in front: Blender's front view, Maya's), as thumbnails of models are
(``scene.THREE_QUARTER``).  A model that is an open room or box -- a Cornell box, a stage set --
is seen through its open side: where the model's bounding box is closed off by a wall on the
front (+Z) side, triangles lying in a thin slab at that side of the box covering most of it, and
another side (-Z, +X, -X) is open, covered hardly at all, the camera looks in through that side,
straight on.  Y-up models that are closed all round, or open all round, never turn."""

from __future__ import annotations

import math

import numpy as np

#: (yaw, pitch) in degrees of the three-quarter view (``scene.THREE_QUARTER``)
THREE_QUARTER_ANGLES = (math.degrees(math.atan2(1.6, 2.2)), math.degrees(math.atan2(1.1, math.hypot(1.6, 2.2))))
WALL, OPEN = 0.8, 0.2  # a side covered this much is closed off; this little, open
SLAB = 0.03  # of the box's extent: how near its side a triangle lies to count as that side's wall
#: the sides tried, in order, and the orbit yaw that looks in through each
SIDES = (("+z", 2, 1.0, 0.0), ("-z", 2, -1.0, 180.0), ("+x", 0, 1.0, 90.0), ("-x", 0, -1.0, -90.0))


def coverage(positions: np.ndarray, triangles: np.ndarray, axis: int, sign: float, grid: int = 32) -> float:
    """How much of the bounding box's side (``axis``, ``sign``) is covered by triangles lying in
    a thin slab at that side: the share of a ``grid`` x ``grid`` raster of the side that they
    cover (triangles seen face-on through the side, rasterised by their bounding boxes' cells'
    centres tested inside)."""
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    extent = hi - lo
    if extent[axis] <= 0 or len(triangles) == 0:
        return 0.0
    side = hi[axis] if sign > 0 else lo[axis]
    tri = positions[triangles]
    near = np.all(np.abs(tri[:, :, axis] - side) <= SLAB * extent[axis], axis=1)
    u, v = [a for a in range(3) if a != axis]
    if extent[u] <= 0 or extent[v] <= 0:
        return 0.0
    covered = np.zeros((grid, grid), bool)
    centres = (np.arange(grid) + 0.5) / grid
    for t in tri[near]:
        p = np.stack([(t[:, u] - lo[u]) / extent[u], (t[:, v] - lo[v]) / extent[v]], axis=1)
        i0, i1 = (np.clip(np.floor(p.min(0) * grid), 0, grid - 1).astype(int),
                  np.clip(np.ceil(p.max(0) * grid), 0, grid).astype(int))
        cu, cv = np.meshgrid(centres[i0[0]:i1[0]], centres[i0[1]:i1[1]], indexing="ij")
        if cu.size == 0:
            continue
        inside = _inside(p, cu, cv)
        covered[i0[0]:i1[0], i0[1]:i1[1]] |= inside
    return float(covered.mean())


def _inside(p: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Points (x, y) inside the 2-D triangle ``p`` (either winding; its edges included)."""
    def edge(a, b):
        return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])

    e = np.stack([edge(p[0], p[1]), edge(p[1], p[2]), edge(p[2], p[0])])
    return np.all(e >= -1e-12, axis=0) | np.all(e <= 1e-12, axis=0)


def open_side(positions: np.ndarray, triangles: np.ndarray) -> str | None:
    """The side to look in through ("-z", "+x", "-x"), or None: the front is not walled off, or no
    other side is open."""
    if coverage(positions, triangles, 2, 1.0) < WALL:
        return None
    for name, axis, sign, _ in SIDES[1:]:
        if coverage(positions, triangles, axis, sign) <= OPEN:
            return name
    return None


def default_view(positions: np.ndarray | None, triangles: np.ndarray | None) -> tuple[float, float]:
    """``(yaw, pitch)`` in degrees of the orbit camera a preview opens with (see the module)."""
    if positions is None or len(positions) == 0:
        return THREE_QUARTER_ANGLES
    side = open_side(np.asarray(positions, np.float64), np.asarray(triangles))
    if side is None:
        return THREE_QUARTER_ANGLES
    return next(yaw for name, _, _, yaw in SIDES if name == side), 0.0


__all__ = ["THREE_QUARTER_ANGLES", "coverage", "default_view", "open_side"]
