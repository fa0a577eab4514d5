"""Camera and model transforms, in float64 (the GPU gets them as float32).

Conventions (the ``render`` contract): right-handed world, +Y up; the camera
looks at the origin; vertical field of view; square images; row 0 of an
image is the top.
"""

from __future__ import annotations

import math

import numpy as np


def safe_unit(v) -> np.ndarray:
    """``v`` scaled to length 1; a zero vector stays zero (no NaN)."""
    v = np.asarray(v, np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def look_at(eye, target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """World -> camera matrix.  When ``up`` is parallel to the view direction
    (a camera straight above or below), +Z or -Z is used as up instead."""
    eye = np.asarray(eye, np.float64)
    f = np.asarray(target, np.float64) - eye
    n = np.linalg.norm(f)
    f = f / n if n > 0 else np.array([0.0, 0.0, -1.0])
    up = np.asarray(up, np.float64)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9:
        up = np.array([0.0, 0.0, -1.0 if f[1] > 0 else 1.0])
        s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float = 1.0, near: float = 0.01, far: float = 100.0) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def clip_planes(eye) -> tuple[float, float]:
    """``(near, far)`` for a camera at ``eye`` looking at a model inside the unit sphere: 0.01..100,
    and from a camera further away than 40 (a USD asset's own camera), planes around the sphere."""
    d = float(np.linalg.norm(np.asarray(eye, np.float64)))
    return (0.01, 100.0) if d < 40.0 else (max(0.01, 0.5 * (d - 1.0)), d + 2.0)


def scale_matrix(sx: float, sy: float, sz: float) -> np.ndarray:
    return np.diag([sx, sy, sz, 1.0])


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """The cofactor matrix of the model's upper 3x3: ``det(M) * inverse(M).T``.

    It maps normals like the inverse-transpose (up to a positive or negative
    scale, removed by normalising, with the sign fixed so orientation is kept),
    and unlike the inverse it is defined for a singular scale such as
    (1, 0, 1): a flattened sphere then gets +-Y normals, never NaN.
    """
    a = np.asarray(model, np.float64)[:3, :3]
    c = np.empty((3, 3))
    c[0] = np.cross(a[:, 1], a[:, 2])
    c[1] = np.cross(a[:, 2], a[:, 0])
    c[2] = np.cross(a[:, 0], a[:, 1])
    cof = c.T  # rows of c are det * inverse(a); its transpose is the cofactor matrix
    det = float(np.dot(a[:, 0], c[0]))
    if det < 0:  # a mirroring transform: keep normals pointing outward
        cof = -cof
    return cof
