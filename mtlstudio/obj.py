"""A small Wavefront OBJ reader: geometry split by material, as plain numpy data.

Why not trimesh for this: mtlstudio needs the exact ``usemtl`` and
``mtllib`` names (bytes that may not be UTF-8, names with spaces), faces
that ``usemtl`` an unknown material kept and reported, and objects with no
faces reported rather than dropped silently; trimesh re-reads the MTL itself
(losing options) and merges or renames materials.  This reader keeps all of
that and nothing else: ``v vt vn f usemtl mtllib o g`` (with negative
indices, polygons as triangle fans, ``\\`` continuations); other statements
are skipped.  Like the MTL parser it never opens a file itself.
"""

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


@dataclass
class ObjModel:
    mtllibs: list[str]
    parts: list[ObjPart]
    vertices: np.ndarray  # (n, 3): every v of the file
    warnings: list[tuple[int, str]]  # (line, message)
    objects: list[str] = field(default_factory=list)  # o / g names in order


def _num(tok, lineno, col):
    try:
        x = float(tok)
    except ValueError:
        raise ObjError(lineno, col, f"expected a number, found '{tok}'") from None
    if x - x != 0.0:
        raise ObjError(lineno, col, f"'{tok}' is not a finite number")
    return x


def parse_obj(data: bytes) -> ObjModel:
    """Parse OBJ bytes.  Raises ``ObjError`` (with line and column) on malformed geometry."""
    text = data.decode("utf-8", "surrogateescape")
    if "\0" in text:
        raise ObjError(text.count("\n", 0, text.index("\0")) + 1, 1, "the file holds NUL bytes: not a text OBJ file")
    text = text.replace("\\\r\n", " ").replace("\\\n", " ")
    v: list = []
    vt: list = []
    vn: list = []
    mtllibs: list[str] = []
    warnings: list[tuple[int, str]] = []
    objects: list[str] = []
    # material -> (pos idx, uv idx, normal idx) corner lists
    corners: dict = {}
    groups: dict = {}
    current = None
    group = None
    order: list = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line[0] == "#":
            continue
        kw = line.split(None, 1)[0]
        rest = line[len(kw):].strip()
        if kw == "v":
            t = rest.split()
            if len(t) < 3:
                raise ObjError(lineno, 3, f"v expects 3 numbers, got {len(t)}")
            v.append([_num(x, lineno, 3) for x in t[:3]])
        elif kw == "vt":
            t = rest.split()
            if not t:
                raise ObjError(lineno, 4, "vt expects 1 to 3 numbers, got 0")
            u = _num(t[0], lineno, 4)
            vt.append([u, _num(t[1], lineno, 4) if len(t) > 1 else 0.0])
        elif kw == "vn":
            t = rest.split()
            if len(t) < 3:
                raise ObjError(lineno, 4, f"vn expects 3 numbers, got {len(t)}")
            vn.append([_num(x, lineno, 4) for x in t[:3]])
        elif kw == "f":
            toks = rest.split()
            if len(toks) < 3:
                raise ObjError(lineno, 3, f"a face needs 3 corners or more, got {len(toks)}")
            face = []
            for tok in toks:
                parts = tok.split("/")
                idx = []
                for k, (p, n) in enumerate(zip(parts + ["", ""], (len(v), len(vt), len(vn)))):
                    if k > 2:
                        break
                    if p == "":
                        idx.append(-1)
                        continue
                    try:
                        i = int(p)
                    except ValueError:
                        raise ObjError(lineno, 3, f"bad face corner '{tok}'") from None
                    i = i - 1 if i > 0 else n + i
                    if not 0 <= i < n:
                        raise ObjError(lineno, 3, f"face corner '{tok}' refers to a missing vertex")
                    idx.append(i)
                if idx[0] < 0:
                    raise ObjError(lineno, 3, f"face corner '{tok}' has no vertex")
                face.append(idx)
            if current not in corners:
                corners[current] = []
                groups[current] = []
                order.append(current)
            lst = corners[current]
            for k in range(1, len(face) - 1):
                lst.extend((face[0], face[k], face[k + 1]))
            if group is not None and group not in groups[current]:
                groups[current].append(group)
        elif kw == "usemtl":
            current = rest or None
        elif kw == "mtllib":
            if rest:
                mtllibs.append(rest)
        elif kw in ("o", "g"):
            group = rest or None
            if group:
                objects.append(group)
    vertices = np.asarray(v, np.float64).reshape(-1, 3)
    uvs_all = np.asarray(vt, np.float64).reshape(-1, 2)
    nrm_all = np.asarray(vn, np.float64).reshape(-1, 3)
    parts = []
    for mat in order:
        c = np.asarray(corners[mat], np.int64).reshape(-1, 3)
        pos = vertices[c[:, 0]]
        uv = uvs_all[np.maximum(c[:, 1], 0)] if (c[:, 1] >= 0).any() else None
        if uv is not None:
            uv[c[:, 1] < 0] = 0.0
        nrm = nrm_all[np.maximum(c[:, 2], 0)] if (c[:, 2] >= 0).any() else None
        if nrm is not None and (c[:, 2] < 0).any():
            nrm = None  # mixed: recompute all of them
        parts.append(ObjPart(mat, pos, uv, nrm, c[:, 0], groups[mat]))
    if not parts:
        warnings.append((0, "the OBJ has no faces"))
    return ObjModel(mtllibs, parts, vertices, warnings, objects)


def smooth_normals(model: ObjModel) -> None:
    """Fill missing normals with area-weighted vertex normals shared across parts."""
    acc = np.zeros_like(model.vertices)
    for part in model.parts:
        p = part.positions.reshape(-1, 3, 3)
        fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        for k in range(3):
            np.add.at(acc, part.position_index.reshape(-1, 3)[:, k], fn)
    ln = np.linalg.norm(acc, axis=1, keepdims=True)
    unit = np.divide(acc, ln, out=np.zeros_like(acc), where=ln > 0)
    for part in model.parts:
        if part.normals is None:
            part.normals = unit[part.position_index]
