"""Click on the model to select its material: the part under a pixel of the picture, found by
casting the pixel's ray through the camera (the renderer's own view and perspective, float64)
against every triangle of the parts (Moller-Trumbore, all triangles at once), the nearest hit
winning.  Back faces count too: the preview draws both sides."""

from __future__ import annotations

import math

import numpy as np


def ray(camera, size: int, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
    """``(origin, unit direction)`` in world space of pixel ``(x, y)`` (y down) of a square
    picture of ``size`` pixels."""
    from mtlstudio.preview.transforms import look_at

    view = np.asarray(look_at(camera.position, camera.target, camera.up), np.float64)
    half = math.tan(math.radians(camera.fov_deg) / 2.0)
    d_eye = np.array([(2.0 * x / size - 1.0) * half, (1.0 - 2.0 * y / size) * half, -1.0])
    d = view[:3, :3].T @ d_eye
    return np.asarray(camera.position, np.float64), d / np.linalg.norm(d)


def hit_distance(origin, direction, positions: np.ndarray, triangles: np.ndarray) -> float:
    """The nearest distance along the ray to any triangle (inf: none)."""
    if len(triangles) == 0:
        return math.inf
    p = np.asarray(positions, np.float64)[triangles]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    h = np.cross(direction, e2)
    a = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(a) > 1e-12
    f = np.divide(1.0, a, out=np.zeros_like(a), where=ok)
    s = origin - p[:, 0]
    u = f * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = f * (q @ direction)
    t = f * np.einsum("ij,ij->i", e2, q)
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
    return float(t[hit].min()) if hit.any() else math.inf


def part_under(parts, camera, size: int, x: float, y: float) -> int | None:
    """The index of the part (``[(name, Mesh)]``) seen at pixel ``(x, y)``, or None (background)."""
    origin, direction = ray(camera, size, x, y)
    best, index = math.inf, None
    for i, (_, mesh) in enumerate(parts):
        t = hit_distance(origin, direction, mesh.positions, mesh.indices)
        if t < best:
            best, index = t, i
    return index


__all__ = ["hit_distance", "part_under", "ray"]
