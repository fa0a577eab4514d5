"""The quick reading of an OBJ: the numbers of its v / vt / vn / f lines scanned in one pass by the
native scanner (``native_scan.c``, built by ``pip install`` where a C compiler is found), the
rest assembled with numpy.  Anything the careful parser might read otherwise (a malformed number,
Unicode line breaks, mixed face formats) raises ``Irregular``, and ``obj.py`` hands the file to
the careful parser."""

from __future__ import annotations

import numpy as np

from mtlstudio.geometry.obj_model import Irregular, ObjModel, ObjPart, smoothing_id
from mtlstudio.mtl.lines import argument

try:  # the native number scanner (setup.py builds it where a C compiler is found)
    from mtlstudio.geometry import native_scan
except ImportError:  # pragma: no cover - depends on the build
    native_scan = None

#: whether the native scanner was built (else every file is read by the careful parser)
NATIVE = native_scan is not None


def parse_fast(data: bytes) -> ObjModel:
    """The model through the native scanner.  Raises ``Irregular`` for anything the careful parser
    must read (or when the scanner was not built)."""
    if native_scan is None:
        raise Irregular
    return _assemble(*_scan_native(data))


def _scan_native(data: bytes):
    """``(v, vt, vn, corners, counts, face_rows, state_lines)``: the v / vt / vn rows (float64), the
    face corners as zero-based (v, vt, vn) indices (-1: absent), the corners per face and the line
    index of each face, and ``(line index, bytes)`` of the usemtl / mtllib / o / g lines."""
    scanned = native_scan.scan(data)
    if scanned is None:
        raise Irregular
    v, vt, vn, corners, counts, rows, state = scanned
    return (np.frombuffer(v, np.float64).reshape(-1, 3), np.frombuffer(vt, np.float64).reshape(-1, 2),
            np.frombuffer(vn, np.float64).reshape(-1, 3), np.frombuffer(corners, np.int64).reshape(-1, 3),
            np.frombuffer(counts, np.int64), np.frombuffer(rows, np.int64), state)


def _assemble(v, vt, vn, corners, counts, face_rows, state_lines) -> ObjModel:
    """The model from the scanned numbers: triangle fans, and a part per material."""
    mats: list = []
    mat_index: dict = {}
    groups: list = []
    mtllibs: list[str] = []
    objects: list[str] = []
    kinds: list[str] = []
    mat_rows, mat_ids, grp_rows, grp_ids, s_rows, s_ids = [], [], [], [], [], []
    s_names: dict = {}
    for r, text in state_lines:
        line = text.decode("utf-8", "surrogateescape").strip()
        kw = line.split(None, 1)[0] if line else ""
        rest = argument(line[len(kw):].strip())  # (without an inline comment)
        if kw == "usemtl":
            name = rest  # ("" is a name, as in the careful parser)
            if name not in mat_index:
                mat_index[name] = len(mats)
                mats.append(name)
            mat_rows.append(r)
            mat_ids.append(mat_index[name])
        elif kw == "mtllib":
            if rest:
                mtllibs.append(rest)
        elif kw in ("o", "g"):
            if rest:
                objects.append(rest)
                kinds.append(kw)
                groups.append(rest)
            grp_rows.append(r)
            grp_ids.append(len(groups) - 1 if rest else -1)
        elif kw == "s":
            s_rows.append(r)
            s_ids.append(smoothing_id(rest, s_names))
        elif kw in ("v", "vt", "vn", "f"):  # told apart by Unicode blanks the scanner does not know
            raise Irregular
    ntri = counts - 2
    first = np.cumsum(counts) - counts
    face_of_tri = np.repeat(np.arange(len(counts)), ntri)
    kk = np.arange(int(ntri.sum())) - np.repeat(np.cumsum(ntri) - ntri, ntri) + 1
    tri = np.stack([first[face_of_tri], first[face_of_tri] + kk, first[face_of_tri] + kk + 1], axis=1)
    # the material / group in force at each face: the last usemtl / o / g line above it
    def state(rows, ids):
        if not rows:
            return np.full(len(face_rows), -1, np.int64)
        pos = np.searchsorted(np.asarray(rows), face_rows) - 1
        return np.where(pos >= 0, np.asarray(ids, np.int64)[np.maximum(pos, 0)], -1)

    fmat = state(mat_rows, mat_ids)[face_of_tri]
    fgrp = state(grp_rows, grp_ids)[face_of_tri]
    fsmooth = np.maximum(state(s_rows, s_ids), 0)[face_of_tri] if any(s_ids) else None
    parts = []
    # (1-D gathers, column by column: numpy's are faster than its gathers of rows; docs/benchmarks.md)
    cv, ct, cn = (np.ascontiguousarray(corners[:, j]) for j in range(3))
    used = list(dict.fromkeys(fmat.tolist()))  # (the materials, in the order of first use)
    for m in used:
        rows = np.flatnonzero(fmat == m) if len(used) > 1 else np.arange(len(fmat))
        at = np.take(tri, rows, axis=0).reshape(-1)
        pv, pt, pn = np.take(cv, at), np.take(ct, at), np.take(cn, at)
        uv = None
        if (pt >= 0).any():
            uv = np.take(vt, np.maximum(pt, 0), axis=0)
            uv[pt < 0] = 0.0
        nrm = np.take(vn, pn, axis=0) if len(vn) and (pn >= 0).all() else None
        gids = sorted(set(np.take(fgrp, rows).tolist()) - {-1})
        parts.append(ObjPart(mats[m] if m >= 0 else None, np.take(v, pv, axis=0), uv, nrm, pv,
                             list(dict.fromkeys(groups[g] for g in gids)), np.take(fgrp, rows), np.take(kk == 1, rows),
                             None if fsmooth is None else np.take(fsmooth, rows),
                             pt >= 0 if uv is not None and (pt < 0).any() else None))
    warnings = [] if parts else [(0, "the OBJ has no faces")]
    return ObjModel(mtllibs, parts, v, warnings, objects, kinds)
