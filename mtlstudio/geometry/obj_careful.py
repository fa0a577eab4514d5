"""The careful OBJ parser: line by line, every statement checked, an ``ObjError`` with the exact line
and column for malformed geometry.  It reads every file the quick path declines."""

from __future__ import annotations

import numpy as np

from mtlstudio.geometry.obj_model import ObjError, ObjModel, ObjPart, smoothing_id
from mtlstudio.mtl.lines import argument


def _num(tok, lineno, col):
    # one number grammar with the MTL reader: ASCII digits, no "_" separators (float() takes "1_0"
    # and Arabic-Indic digits, which no exporter writes and the MTL reader refuses)
    try:
        if not tok.isascii() or "_" in tok:
            raise ValueError
        x = float(tok)
    except ValueError:
        raise ObjError(lineno, col, f"expected a number, found '{tok}'") from None
    if x - x != 0.0:
        raise ObjError(lineno, col, f"'{tok}' is not a finite number")
    return x


def parse_careful(data: bytes) -> ObjModel:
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
    kinds: list[str] = []
    # material -> (pos idx, uv idx, normal idx) corner lists
    corners: dict = {}
    groups: dict = {}
    tri_groups: dict = {}
    starts: dict = {}  # material -> face_start of each triangle
    smoothing: dict = {}  # material -> smoothing group of each triangle
    s_names: dict = {}
    s_now = 0
    current = None
    group = None
    order: list = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line[0] == "#":
            continue
        kw = line.split(None, 1)[0]
        rest = line[len(kw):].strip()
        if "#" in rest:  # a comment after the numbers; a name statement's (a '#' after a blank)
            rest = rest.split("#", 1)[0].strip() if kw in ("v", "vt", "vn", "f") else argument(rest)
        if kw in ("v", "vn"):
            t = rest.split()
            col = len(kw) + 2  # the first number's column
            if len(t) < 3:
                raise ObjError(lineno, col, f"{kw} expects 3 numbers, got {len(t)}")
            (v if kw == "v" else vn).append([_num(x, lineno, col) for x in t[:3]])
        elif kw == "vt":
            t = rest.split()
            if not t:
                raise ObjError(lineno, 4, "vt expects 1 to 3 numbers, got 0")
            u = _num(t[0], lineno, 4)
            vt.append([u, _num(t[1], lineno, 4) if len(t) > 1 else 0.0])
        elif kw == "f":
            face = _face(rest, lineno, len(v), len(vt), len(vn))
            if current not in corners:
                corners[current] = []
                groups[current] = []
                tri_groups[current] = []
                starts[current] = []
                smoothing[current] = []
                order.append(current)
            lst = corners[current]
            for k in range(1, len(face) - 1):
                lst.extend((face[0], face[k], face[k + 1]))
            tri_groups[current].extend([len(objects) - 1 if group is not None else -1] * (len(face) - 2))
            starts[current].extend([True] + [False] * (len(face) - 3))
            smoothing[current].extend([s_now] * (len(face) - 2))
            if group is not None and group not in groups[current]:
                groups[current].append(group)
        elif kw == "usemtl":
            current = rest  # ("" is a name: Blender writes `newmtl ` and `usemtl ` for a nameless material)
        elif kw == "mtllib":
            if rest:
                mtllibs.append(rest)
        elif kw == "s":
            s_now = smoothing_id(rest, s_names)
        elif kw in ("o", "g"):
            group = rest or None
            if group:
                objects.append(group)
                kinds.append(kw)
    vertices = np.asarray(v, np.float64).reshape(-1, 3)
    parts = _parts(order, corners, groups, tri_groups, starts, vertices, vt, vn)
    for part, mat in zip(parts, order):
        part.smoothing = np.asarray(smoothing[mat], np.int64) if s_names else None
    if not parts:
        warnings.append((0, "the OBJ has no faces"))
    return ObjModel(mtllibs, parts, vertices, warnings, objects, kinds)


def _face(rest: str, lineno: int, nv: int, nt: int, nn: int) -> list[list[int]]:
    """The corners of an ``f`` line as zero-based (v, vt, vn) indices, -1 where absent."""
    toks = rest.split()
    if len(toks) < 3:
        raise ObjError(lineno, 3, f"a face needs 3 corners or more, got {len(toks)}")
    face = []
    for tok in toks:
        parts = tok.split("/")
        idx = []
        for k, (p, n) in enumerate(zip(parts + ["", ""], (nv, nt, nn))):
            if k > 2:
                break
            if p == "":
                idx.append(-1)
                continue
            try:
                if not p.isascii() or "_" in p:
                    raise ValueError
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
    return face


def _parts(order, corners, groups, tri_groups, starts, vertices, vt, vn) -> list[ObjPart]:
    """One ``ObjPart`` per material, in the order the materials were first used."""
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
        part = ObjPart(mat, pos, uv, nrm, c[:, 0], groups[mat], np.asarray(tri_groups[mat], np.int64),
                       np.asarray(starts[mat], bool))
        if uv is not None and (c[:, 1] < 0).any():
            part.uv_known = c[:, 1] >= 0
        parts.append(part)
    return parts
