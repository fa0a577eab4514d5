"""Preview meshes as plain float64 arrays: the built-in sphere, cube and plane, and OBJ files.

The ``sphere`` has radius 1 at the origin; 128 x 64 segments keep Phong
shading within 1/255 of the exact sphere away from the silhouette
(``tests/test_render.py`` checks it against an exact ray-cast) while a 512 x 512
frame stays interactive on llvmpipe (docs/benchmarks.md, design measurements).  ``cube`` is [-1, 1]^3,
``plane`` the square [-1, 1]^2 in the XY plane facing +Z (the camera), ``ball`` a shader ball
(a lathed ball with a groove, on a neck and a round base: convex, concave and flat parts, hard
and soft edges, as material previews in other tools have; within the unit sphere).
Triangles wind counter-clockwise seen from outside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: the built-in preview meshes, by name (``--mesh``, the editor's mesh menu)
BUILTIN_MESHES = ("sphere", "cube", "plane", "ball")


@dataclass
class Mesh:
    positions: np.ndarray  # (n, 3) float64
    normals: np.ndarray  # (n, 3)
    uvs: np.ndarray  # (n, 2)
    tangents: np.ndarray | None  # (n, 4): xyz along +u, w = handedness of +v; None: computed on first use
    indices: np.ndarray  # (m, 3) int
    name: str = "mesh"
    single_sided: bool = False  # back faces culled (a USD mesh that is not doubleSided); else both sides drawn

    def tangent_frames(self) -> np.ndarray:
        """The (n, 4) tangents; a mesh made without them gets them from its UVs here, once (only
        normal and bump maps need them, so models are read without)."""
        if self.tangents is None:
            self.tangents = compute_tangents(self.positions, self.normals, self.uvs, self.indices)
        return self.tangents

    def flat(self) -> "Mesh":
        """The same triangles with unshared vertices and facet normals (flat shading)."""
        idx = self.indices.reshape(-1)
        p = self.positions[self.indices]
        fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        ln = np.linalg.norm(fn, axis=1, keepdims=True)
        fn = np.divide(fn, ln, out=np.zeros_like(fn), where=ln > 0)
        return Mesh(self.positions[idx], np.repeat(fn, 3, axis=0), self.uvs[idx],
                    None if self.tangents is None else self.tangents[idx], np.arange(len(idx)).reshape(-1, 3),
                    self.name + ":flat", self.single_sided)

    def interleaved(self, tangents: bool = True) -> np.ndarray:
        """float32 vertex data: position, normal, uv, tangent (12 floats per vertex); with
        ``tangents=False`` (a program without normal or bump maps) the tangent is a constant +X."""
        out = np.empty((len(self.positions), 12), np.float32)
        out[:, 0:3] = self.positions
        out[:, 3:6] = self.normals
        out[:, 6:8] = self.uvs
        out[:, 8:12] = self.tangent_frames() if tangents else (1.0, 0.0, 0.0, 1.0)
        return out


def _orient(positions, normals, indices):
    """Make each triangle counter-clockwise around its vertex normals."""
    p = positions[indices]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("ij,ij->i", fn, normals[indices].sum(axis=1)) < 0
    indices = indices.copy()
    indices[flip] = indices[flip][:, ::-1]
    return indices


def sphere(segments: int = 128, rings: int = 64) -> Mesh:
    j = np.arange(segments + 1)
    i = np.arange(rings + 1)
    u = j / segments
    v = 1.0 - i / rings
    theta = np.pi * i / rings  # from +Y
    phi = 2.0 * np.pi * u - np.pi  # u = 0.5 faces +Z
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    pos = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], axis=-1).reshape(-1, 3)
    # exact unit normals (and exact poles)
    pos[np.abs(pos) < 1e-15] = 0.0
    nrm = pos / np.linalg.norm(pos, axis=1, keepdims=True)
    uu, vv = np.meshgrid(u, v, indexing="xy")
    uvs = np.stack([uu, vv], axis=-1).reshape(-1, 2)
    tan = np.stack([np.cos(ph), np.zeros_like(ph), -np.sin(ph)], axis=-1).reshape(-1, 3)
    tangents = np.hstack([tan, np.ones((len(tan), 1))])
    w = segments + 1
    a = (i[:-1, None] * w + j[None, :-1]).reshape(-1)
    b, c, d = a + w, a + w + 1, a + 1
    # skip the degenerate triangles at the poles
    top = np.repeat(np.arange(rings) == 0, segments)
    bottom = np.repeat(np.arange(rings) == rings - 1, segments)
    t1 = np.stack([a, b, c], axis=1)[~bottom]
    t2 = np.stack([a, c, d], axis=1)[~top]
    tris = np.vstack([t1, t2])
    return Mesh(pos, nrm, uvs, tangents, _orient(pos, nrm, tris), "sphere")


def plane() -> Mesh:
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float64)
    nrm = np.tile([0.0, 0.0, 1.0], (4, 1))
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)
    tan = np.tile([1.0, 0.0, 0.0, 1.0], (4, 1))
    return Mesh(pos, nrm, uvs, tan, np.array([[0, 1, 2], [0, 2, 3]]), "plane")


def cube() -> Mesh:
    faces = []  # (normal, u axis, v axis)
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            faces.append((n, u, v))
    pos, nrm, uvs, tan, idx = [], [], [], [], []
    for k, (n, u, v) in enumerate(faces):
        for (a, b) in ((0, 0), (1, 0), (1, 1), (0, 1)):
            pos.append(n + (2 * a - 1) * u + (2 * b - 1) * v)
            nrm.append(n)
            uvs.append((a, b))
            tan.append(np.append(u, 1.0))
        o = 4 * k
        idx += [[o, o + 1, o + 2], [o, o + 2, o + 3]]
    pos, nrm = np.array(pos), np.array(nrm)
    return Mesh(pos, nrm, np.array(uvs, np.float64), np.array(tan), _orient(pos, nrm, np.array(idx)), "cube")


#: the shader ball's profile, bottom centre to top centre: (r, y) corners of smooth runs; each run
#: is sampled on its own and meets the next at a hard edge
def _ball_profile():
    base = [(0.0, -0.86), (0.70, -0.86)]
    rim = [(0.70 + 0.06 * math.sin(t), -0.80 - 0.06 * math.cos(t)) for t in np.linspace(0.0, math.pi / 2, 7)][1:]
    rim += [(0.70 + 0.06 * math.cos(t), -0.80 + 0.06 * math.sin(t)) for t in np.linspace(0.0, math.pi / 2, 7)][1:]
    top_of_base = [(0.70, -0.74), (0.30, -0.74)]
    neck = [(0.30 - 0.12 * math.sin(t), -0.74 + 0.22 * (1 - math.cos(t))) for t in np.linspace(0, math.pi / 2, 9)]
    # the ball: centre (0, 0.08), radius 0.62, from where the neck meets it to the top, with a groove
    # round it just above the equator
    start = math.asin((0.18 - 0.0) / 0.62)
    ball = []
    for t in np.linspace(-math.pi / 2 + start, math.pi / 2, 97):
        groove = 0.045 * math.exp(-((t - 0.28) / 0.05) ** 2)
        r = 0.62 - groove
        ball.append((max(0.0, r * math.cos(t)), 0.08 + r * math.sin(t)))
    ball[-1] = (0.0, ball[-1][1])
    return [base, rim, top_of_base, neck, ball]


def ball(segments: int = 96) -> Mesh:
    """The shader ball: each profile run lathed round +Y; u round it, v up its profile."""
    runs = _ball_profile()
    total = sum(math.dist(a, b) for run in runs for a, b in zip(run, run[1:]))
    pos, nrm, uvs, tris, walked = [], [], [], [], 0.0
    phi = np.linspace(-math.pi, math.pi, segments + 1)  # u = 0.5 faces +Z, as on the sphere
    for run in runs:
        pts = np.asarray(run, np.float64)
        seg = np.diff(pts, axis=0)
        seg_n = np.stack([seg[:, 1], -seg[:, 0]], axis=1)  # outward: the tangent turned clockwise
        seg_n /= np.maximum(np.linalg.norm(seg_n, axis=1, keepdims=True), 1e-12)
        pn = np.vstack([seg_n[:1], seg_n[:-1] + seg_n[1:], seg_n[-1:]])  # smooth within the run
        pn /= np.maximum(np.linalg.norm(pn, axis=1, keepdims=True), 1e-12)
        lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(seg, axis=1))])
        first = len(pos) and sum(len(p) for p in pos)
        for k, ((r, y), (nr, ny)) in enumerate(zip(pts, pn)):
            pos.append(np.stack([r * np.sin(phi), np.full_like(phi, y), r * np.cos(phi)], axis=1))
            nrm.append(np.stack([nr * np.sin(phi), np.full_like(phi, ny), nr * np.cos(phi)], axis=1))
            uvs.append(np.stack([(phi + math.pi) / (2 * math.pi), np.full_like(phi, (walked + lengths[k]) / total)],
                                axis=1))
        walked += lengths[-1]
        w = segments + 1
        for k in range(len(pts) - 1):
            a = first + k * w + np.arange(segments)
            b, c, d = a + w, a + w + 1, a + 1
            tris.append(np.stack([a, d, c], axis=1))
            tris.append(np.stack([a, c, b], axis=1))
    pos, nrm, uvs = np.vstack(pos), np.vstack(nrm), np.clip(np.vstack(uvs), 0.0, 1.0)
    pos[:, 1] -= (pos[:, 1].min() + pos[:, 1].max()) / 2  # (centred on the origin, inside the unit sphere)
    pos /= np.linalg.norm(pos, axis=1).max()
    tris = np.vstack(tris)
    p = pos[tris]
    keep = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1) > 1e-12  # (not at the axis)
    tris = _orient(pos, nrm, tris[keep])
    return Mesh(pos, nrm, uvs, compute_tangents(pos, nrm, uvs, tris), tris, "ball")


def _accumulate(n: int, indices: np.ndarray, per_triangle: np.ndarray) -> np.ndarray:
    """Sum a per-triangle vector onto each triangle's three vertices (bincount: far faster than add.at)."""
    idx = indices.reshape(-1)
    vals = np.repeat(per_triangle, 3, axis=0)
    return np.stack([np.bincount(idx, vals[:, j], minlength=n) for j in range(3)], axis=1)


def compute_tangents(positions, normals, uvs, indices) -> np.ndarray:
    """Per-vertex tangents from UVs (accumulated per triangle, then Gram-Schmidt)."""
    p = positions[indices]
    t = uvs[indices]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.divide(1.0, det, out=np.zeros_like(det), where=np.abs(det) > 1e-20)
    tu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r[:, None]
    tv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r[:, None]
    T = _accumulate(len(positions), indices, tu)
    B = _accumulate(len(positions), indices, tv)
    T = T - normals * np.einsum("ij,ij->i", T, normals)[:, None]
    ln = np.linalg.norm(T, axis=1, keepdims=True)
    fallback = np.cross(normals, [0.0, 1.0, 0.0])
    fallback[np.linalg.norm(fallback, axis=1) < 1e-6] = [1.0, 0.0, 0.0]
    T = np.where(ln > 1e-12, T / np.where(ln > 0, ln, 1), fallback / np.linalg.norm(fallback, axis=1, keepdims=True))
    w = np.where(np.einsum("ij,ij->i", np.cross(normals, T), B) < 0, -1.0, 1.0)
    return np.hstack([T, w[:, None]])


def sphere_segments(size: int) -> int:
    """The fewest sphere segments whose silhouette stays within a quarter pixel of a circle at this
    image size with the default camera (48 at 256 pixels), between 16 and 128."""
    r_px = 0.43 * size  # the sphere's radius on screen
    seg = math.pi / math.acos(max(-1.0, 1.0 - 0.25 / max(r_px, 1.0)))
    return int(min(128, max(16, 8 * math.ceil(seg / 8))))


def thumbnail_sphere(size: int):
    """The unit sphere tessellated for the thumbnail size (see ``sphere_segments``; at most the
    128 x 64 of ``render``).  Fewer triangles draw much faster on a software rasteriser."""
    seg = sphere_segments(size)
    return sphere(seg, seg // 2)
