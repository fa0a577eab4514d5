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

import re
from dataclasses import dataclass, field

import numpy as np

try:  # the native number scanner (setup.py builds it where a C compiler is found)
    from mtlstudio.geometry import native_scan
except ImportError:  # pragma: no cover - depends on the build
    native_scan = None

#: whether OBJ numbers are read by the native scanner (else by numpy: the same results, slower)
NATIVE = native_scan is not None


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


class _Irregular(Exception):
    """The fast path met something it does not handle; the careful parser takes over."""


#: without the native scanner, below this size (bytes) the line-by-line parser is quicker than numpy
#: (measured: 0.05 against 0.55 ms for 127 bytes, 0.66 against 0.86 ms for 2.3 KB, 12.7 against 4.3 ms
#: for 77 KB); the native scanner is the quickest at every size (0.05 ms for 127 bytes)
SMALL_FILE = 4096


def parse_obj(data: bytes) -> ObjModel:
    """Parse OBJ bytes.  Raises ``ObjError`` (with line and column) on malformed geometry.

    Well-formed files of some size take a vectorised path (numbers parsed in bulk by numpy); anything unusual
    (a malformed number or face, mixed face formats) goes through the line-by-line parser, which
    reports the exact line.
    """
    if len(data) < SMALL_FILE and not NATIVE:  # numpy's fixed costs outweigh the line loop on a few lines
        return _parse_careful(data)
    try:
        return _parse_fast(data)
    except _Irregular:
        return _parse_careful(data)


def _corner_array(tokens: list[str], nv: int, nt: int, nn: int) -> np.ndarray:
    """(n, 3) zero-based (v, vt, vn) indices, -1 where absent, from face corner tokens of one format."""
    joined = " ".join(tokens)
    n = len(tokens)
    slashes = joined.count("/")
    doubles = joined.count("//")
    if slashes == 0:
        cols, k = (0,), 1
    elif doubles == n and slashes == 2 * n:
        cols, k = (0, 2), 2
        joined = joined.replace("//", " ")
    elif doubles == 0 and slashes == n:
        cols, k = (0, 1), 2
    elif doubles == 0 and slashes == 2 * n:
        cols, k = (0, 1, 2), 3
    else:
        raise _Irregular
    try:
        vals = np.array(joined.replace("/", " ").split(), np.int64)
    except ValueError:
        raise _Irregular from None
    if len(vals) != n * k:
        raise _Irregular
    vals = vals.reshape(n, k)
    out = np.full((n, 3), -1, np.int64)
    for j, col in enumerate(cols):
        size = (nv, nt, nn)[col]
        x = vals[:, j]
        x = np.where(x > 0, x - 1, size + x)
        if ((x < 0) | (x >= size)).any() or (vals[:, j] == 0).any():
            raise _Irregular
        out[:, col] = x
    return out


def _floats(lines: list[str], skip: int, width: int, minimum: int) -> np.ndarray:
    if not lines:
        return np.zeros((0, width))
    joined = " ".join(lines).split()
    if len(joined) == minimum * len(lines):  # the common case: exactly the numbers needed
        try:
            arr = np.array(joined, np.float64).reshape(-1, minimum)
        except ValueError:
            raise _Irregular from None
        if not np.isfinite(arr).all():
            raise _Irregular
        return arr if minimum == width else np.hstack([arr, np.zeros((len(arr), width - minimum))])[:, :width]
    parts = [ln[skip:].split() for ln in lines]
    if any(len(p) != minimum for p in parts):
        if any(len(p) < minimum for p in parts):
            raise _Irregular
        parts = [p[:minimum] for p in parts]
    try:
        arr = np.array([x for p in parts for x in p], np.float64).reshape(-1, minimum)
    except ValueError:
        raise _Irregular from None
    if not np.isfinite(arr).all():
        raise _Irregular
    if minimum < width:
        arr = np.hstack([arr, np.zeros((len(arr), width - minimum))])
    return arr[:, :width]


def _line_table(buf: bytes):
    arr = np.frombuffer(buf, np.uint8)
    nl = np.flatnonzero(arr == 10)
    starts = np.r_[0, nl + 1]
    ends = np.r_[nl, len(arr)]
    return arr, starts, ends


def _select(data: bytes, arr, starts, ends, mask, skip, gather: bool = False) -> bytes:
    """The bodies of the selected lines (their first ``skip`` bytes dropped), each ended by a line
    feed.  Selected lines come in runs (all the ``v`` lines, then the ``vt``...): a run is one slice
    of the file with the keyword after each line feed removed by ``bytes.replace``.  Lines whose
    starts were moved (indented lines, ``gather``) are copied byte by byte instead."""
    rows = np.flatnonzero(mask)
    if len(rows) == 0:
        return b""
    if gather:
        s, e = starts[rows] + skip, ends[rows]
        lengths = e - s + 1  # + the line end
        offsets = np.repeat(s - np.r_[0, np.cumsum(lengths)[:-1]], lengths) + np.arange(int(lengths.sum()))
        out = np.take(arr, np.minimum(offsets, len(arr) - 1))
        out[np.cumsum(lengths) - 1] = 10
        return out.tobytes()
    cut = np.flatnonzero(np.diff(rows) != 1) + 1
    firsts, lasts = rows[np.r_[0, cut]], rows[np.r_[cut - 1, len(rows) - 1]]
    prefix = data[starts[rows[0]]:starts[rows[0]] + skip]  # "v ", "vt ", "f "...: the same in every row
    chunks = [data[a + skip:b] for a, b in zip(starts[firsts].tolist(), ends[lasts].tolist())]
    text = b"\n".join(chunks).replace(b"\n" + prefix, b"\n") + b"\n"
    if text.count(b"\n") != len(rows):  # a keyword written another way inside a run
        return _select(data, arr, starts, ends, mask, skip, gather=True)
    return text


def _parse_numbers(text: bytes, dtype, count: int) -> np.ndarray:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        try:
            vals = np.fromstring(text, dtype=dtype, sep=" ")
        except ValueError:  # a word that is no number: the careful parser says where
            raise _Irregular from None
    if len(vals) != count:
        raise _Irregular
    return vals


_NOT_BLANK = bytes(c for c in range(256) if c not in (10, 32))
_DIGITS = b"0123456789-"


def _single_spaced(b: np.ndarray) -> bool:
    """Line-feed-ended lines whose words are split by exactly one space (what exporters write):
    no two blanks (space or line feed) in a row, none first."""
    ws = (b == 32) | (b == 10)
    return len(b) > 0 and not ws[0] and not (ws[1:] & ws[:-1]).any()


def _tokens_per_line(b: np.ndarray, text: bytes | None = None) -> np.ndarray:
    """Words per line of line-feed-ended text (words split by spaces)."""
    if text is not None and _single_spaced(b):  # one more word than spaces: count on the blanks only
        raw = text.translate(None, _NOT_BLANK)
        lines = raw.count(b"\n")
        for words in (3, 4, 2):  # the usual files: every line alike, told by one comparison
            if len(raw) == words * lines and raw == (b" " * (words - 1) + b"\n") * lines:
                return np.full(lines, words, np.int64)
        return np.diff(np.r_[-1, np.flatnonzero(np.frombuffer(raw, np.uint8) == 10)])
    nl = b == 10
    sep = nl | (b == 32)
    tok_start = ~sep & np.r_[True, sep[:-1]]
    line_starts = np.r_[0, np.flatnonzero(nl)[:-1] + 1]
    return np.add.reduceat(tok_start.astype(np.int64), line_starts)


def _uniform_corner_numbers(faces_text: bytes, corners: int) -> int:
    """1, 2 or 3 when every face corner holds that many numbers (``v``, ``v/vt``, ``v/vt/vn`` or
    ``v//vn``), else 0.  With the digits gone a corner's slashes stand together, so the total
    slash count (and no run of three) settles it without looking at each corner."""
    seps = faces_text.translate(None, _DIGITS)
    slashes = seps.count(b"/")
    if slashes == 0:
        return 1
    if slashes == corners and b"//" not in seps:
        return 2
    if slashes == 2 * corners and b"///" not in seps:
        return 3
    return 0


def _rows(data, arr, starts, ends, mask, skip: int, minimum: int, width: int, gather: bool) -> np.ndarray:
    """(lines, width) floats of the selected lines: the first ``width`` numbers of each, missing
    ones (``vt u`` without v) as 0; a line with fewer than ``minimum`` numbers is irregular."""
    text = _select(data, arr, starts, ends, mask, skip, gather)
    n_lines = int(mask.sum())
    if n_lines == 0:
        return np.zeros((0, width))
    b = np.frombuffer(text, np.uint8)
    per_line = _tokens_per_line(b, text)
    vals = _parse_numbers(text, np.float64, int(per_line.sum()))
    if not np.isfinite(vals).all() or per_line.min() < minimum:
        raise _Irregular
    if (per_line == width).all():
        return vals.reshape(-1, width)
    out = np.zeros((n_lines, width))
    first = np.cumsum(per_line) - per_line
    for j in range(width):
        has = per_line > j
        out[has, j] = vals[first[has] + j]
    return out


def _parse_fast(data: bytes, native: bool | None = None) -> ObjModel:
    """The vectorised reading: the numbers through the native scanner (``NATIVE``) or numpy, the
    rest with numpy.  Raises ``_Irregular`` for anything the careful parser must read."""
    if native is None:
        native = NATIVE
    return _assemble(*(_scan_native(data) if native else _scan_numpy(data)))


def _scan_native(data: bytes):
    """``(v, vt, vn, corners, counts, face_rows, state_lines)``: the v / vt / vn rows (float64), the
    face corners as zero-based (v, vt, vn) indices (-1: absent), the corners per face and the line
    index of each face, and ``(line index, bytes)`` of the usemtl / mtllib / o / g lines."""
    scanned = native_scan.scan(data)
    if scanned is None:
        raise _Irregular
    v, vt, vn, corners, counts, rows, state = scanned
    return (np.frombuffer(v, np.float64).reshape(-1, 3), np.frombuffer(vt, np.float64).reshape(-1, 2),
            np.frombuffer(vn, np.float64).reshape(-1, 3), np.frombuffer(corners, np.int64).reshape(-1, 3),
            np.frombuffer(counts, np.int64), np.frombuffer(rows, np.int64), state)


#: bytes that Python's str.splitlines / str.split read as line breaks or blanks and a byte scanner
#: does not (\v \f \x1c-\x1f, U+0085, U+2028, U+2029), NUL, and backslash continuations
_UNSAFE = re.compile(rb"[\x00\\\x0b\x0c\x1c-\x1f]|\xc2\x85|\xe2\x80[\xa8\xa9]")


def _scan_numpy(data: bytes):
    """The numbers of the v / vt / vn / f lines read in bulk by numpy (see ``_scan_native`` for what
    comes back)."""
    if b"\t" in data or _UNSAFE.search(data):
        raise _Irregular
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    arr, starts, ends = _line_table(data)
    ext = np.r_[arr, np.zeros(3, np.uint8)]
    indented = np.flatnonzero((ext[starts] == 32) & (starts < ends))
    if len(indented):  # few lines: skip their leading blanks one by one
        starts = starts.copy()
        for r in indented.tolist():
            while starts[r] < ends[r] and arr[starts[r]] == 32:
                starts[r] += 1
    b0, b1, b2 = ext[starts], ext[starts + 1], ext[starts + 2]
    empty = starts >= ends
    b0 = np.where(empty, 0, b0)
    is_v = (b0 == 118) & (b1 == 32)
    is_vt = (b0 == 118) & (b1 == 116) & (b2 == 32)
    is_vn = (b0 == 118) & (b1 == 110) & (b2 == 32)
    is_f = (b0 == 102) & (b1 == 32)
    # every token count must be regular: 3 per v / vn, 2 per vt (checked by the totals)
    nv, nt, nn = int(is_v.sum()), int(is_vt.sum()), int(is_vn.sum())
    gather = len(indented) > 0
    v = _rows(data, arr, starts, ends, is_v, 2, 3, 3, gather)
    vt = _rows(data, arr, starts, ends, is_vt, 3, 1, 2, gather)
    vn = _rows(data, arr, starts, ends, is_vn, 3, 3, 3, gather)
    state_rows = np.flatnonzero(~(is_v | is_vt | is_vn | is_f | empty | (b0 == 35)))
    face_rows = np.flatnonzero(is_f)
    faces_text = _select(data, arr, starts, ends, is_f, 2, gather)
    fa = np.frombuffer(faces_text, np.uint8)
    if len(face_rows):
        counts = _tokens_per_line(fa, faces_text)
        total = int(counts.sum())
        # numbers per corner: v (1), v/vt (2), v/vt/vn or v//vn (3, the missing vt read as 0)
        k = _uniform_corner_numbers(faces_text, total)
        if k:  # every corner alike (the usual file): no per-corner bookkeeping
            nums = None
            vals = _parse_numbers(faces_text.replace(b"//", b" 0 ").replace(b"/", b" "), np.int64, k * total)
        else:
            is_space = (fa == 32) | (fa == 10)
            # a corner starts at a non-space byte after a space or a line feed
            starts_tok = ~is_space & np.r_[True, is_space[:-1]]
            token = np.cumsum(starts_tok) - 1  # corner index of every byte
            slashes = np.bincount(token[fa == 47], minlength=total)
            if slashes.max(initial=0) > 2:
                raise _Irregular
            nums = slashes + 1
            vals = _parse_numbers(faces_text.replace(b"//", b" 0 ").replace(b"/", b" "), np.int64, int(nums.sum()))
            off = np.cumsum(nums) - nums
        corners = np.full((total, 3), -1, np.int64)
        for col, kind in enumerate((is_v, is_vt, is_vn)):
            if nums is None:
                if col >= k:
                    continue
                has = np.ones(total, bool)
                x = vals[col::k]
            else:
                has = nums > col
                x = vals[off[has] + col]
            size = (nv, nt, nn)[col]
            if col == 0 and (x == 0).any():
                raise _Irregular
            present = x != 0
            # an index counts among the vertices read so far (a negative one back from the last of
            # them), not among the file's total: all of them when they all come before the faces
            rows_of_kind = np.flatnonzero(kind)
            before = size
            if (x < 0).any() or (size and rows_of_kind[-1] > face_rows[0]):
                # per face line, then to its corners (faces are fewer than corners)
                before = np.repeat(np.searchsorted(rows_of_kind, face_rows), counts)[has]
            x2 = np.where(x > 0, x - 1, before + x)
            if ((present & ((x2 < 0) | (x2 >= before)))).any():
                raise _Irregular
            corners[np.flatnonzero(has)[present], col] = x2[present]
        if counts.min() < 3:
            raise _Irregular
    else:
        counts = np.zeros(0, np.int64)
        corners = np.zeros((0, 3), np.int64)
    return v, vt, vn, corners, counts, face_rows, [(r, data[starts[r]:ends[r]]) for r in state_rows.tolist()]


def _assemble(v, vt, vn, corners, counts, face_rows, state_lines) -> ObjModel:
    """The model from the scanned numbers: triangle fans, and a part per material."""
    mats: list = []
    mat_index: dict = {}
    groups: list = []
    mtllibs: list[str] = []
    objects: list[str] = []
    mat_rows, mat_ids, grp_rows, grp_ids = [], [], [], []
    for r, text in state_lines:
        line = text.decode("utf-8", "surrogateescape").strip()
        kw = line.split(None, 1)[0] if line else ""
        rest = line[len(kw):].strip()
        if kw == "usemtl":
            name = rest or None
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
                groups.append(rest)
            grp_rows.append(r)
            grp_ids.append(len(groups) - 1 if rest else -1)
        elif kw in ("v", "vt", "vn", "f"):  # told apart by Unicode blanks the scanner does not know
            raise _Irregular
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
    parts = []
    for m in dict.fromkeys(fmat.tolist()):
        sel_t = fmat == m
        c = corners[tri[sel_t].reshape(-1)]
        uv = None
        if (c[:, 1] >= 0).any():
            uv = vt[np.maximum(c[:, 1], 0)]
            uv[c[:, 1] < 0] = 0.0
        nrm = vn[c[:, 2]] if len(vn) and (c[:, 2] >= 0).all() else None
        gids = sorted(set(fgrp[sel_t].tolist()) - {-1})
        parts.append(ObjPart(mats[m] if m >= 0 else None, v[c[:, 0]], uv, nrm, c[:, 0],
                             list(dict.fromkeys(groups[g] for g in gids)), fgrp[sel_t], (kk == 1)[sel_t]))
    warnings = [] if parts else [(0, "the OBJ has no faces")]
    return ObjModel(mtllibs, parts, v, warnings, objects)


def _parse_careful(data: bytes) -> ObjModel:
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
    tri_groups: dict = {}
    starts: dict = {}  # material -> face_start of each triangle
    current = None
    group = None
    order: list = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line[0] == "#":
            continue
        kw = line.split(None, 1)[0]
        rest = line[len(kw):].strip()
        if kw in ("v", "vt", "vn", "f") and "#" in rest:  # a comment after the numbers
            rest = rest.split("#", 1)[0].strip()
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
                tri_groups[current] = []
                starts[current] = []
                order.append(current)
            lst = corners[current]
            for k in range(1, len(face) - 1):
                lst.extend((face[0], face[k], face[k + 1]))
            tri_groups[current].extend([len(objects) - 1 if group is not None else -1] * (len(face) - 2))
            starts[current].extend([True] + [False] * (len(face) - 3))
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
        parts.append(ObjPart(mat, pos, uv, nrm, c[:, 0], groups[mat], np.asarray(tri_groups[mat], np.int64),
                             np.asarray(starts[mat], bool)))
    if not parts:
        warnings.append((0, "the OBJ has no faces"))
    return ObjModel(mtllibs, parts, vertices, warnings, objects)


def smooth_normals(model: ObjModel) -> None:
    """Fill missing normals with area-weighted vertex normals shared across parts."""
    if all(part.normals is not None for part in model.parts):
        return
    acc = np.zeros_like(model.vertices)
    n = len(model.vertices)
    for part in model.parts:
        if part.normals is not None:
            continue
        p = part.positions.reshape(-1, 3, 3)
        fn = np.repeat(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), 3, axis=0)
        acc += np.stack([np.bincount(part.position_index, fn[:, j], minlength=n) for j in range(3)], axis=1)
    ln = np.linalg.norm(acc, axis=1, keepdims=True)
    unit = np.divide(acc, ln, out=np.zeros_like(acc), where=ln > 0)
    for part in model.parts:
        if part.normals is None:
            part.normals = unit[part.position_index]


def scan_statements(data: bytes, keyword: bytes) -> list[str]:
    """The arguments of every ``keyword`` line (``mtllib``, ``usemtl``) without parsing the file:
    a quick look ahead, e.g. to start reading textures while the geometry is parsed.  Read like
    the parser reads them (UTF-8 with surrogate escapes, stripped); lines carried on with ``\\``
    are not joined, so use the parser's lists for anything that must be exact."""
    out = []
    at = data.find(keyword)
    while at >= 0:
        head = data.rfind(b"\n", 0, at) + 1
        end = at + len(keyword)
        if data[head:at].strip(b" \t") == b"" and data[end:end + 1] in (b" ", b"\t"):
            stop = data.find(b"\n", end)
            rest = data[end:stop if stop >= 0 else len(data)].decode("utf-8", "surrogateescape").strip()
            if rest:
                out.append(rest)
        at = data.find(keyword, end)
    return out


def mtllib_paths(obj_path: str, names: list[str]) -> list[tuple[str, str]]:
    """``(name, path)`` of the libraries an OBJ's ``mtllib`` lines name, relative to its folder
    (``\\`` read as ``/``).  ``mtllib a.mtl b.mtl`` names two files (the OBJ spec) unless
    ``a.mtl b.mtl`` is itself a file (a name with a space, as Blender writes it)."""
    import os

    folder = os.path.dirname(os.path.abspath(obj_path))

    def where(lib):
        return os.path.normpath(os.path.join(folder, lib.replace("\\", "/")))

    out = []
    for lib in names:
        words = lib.split()
        for name in [lib] if len(words) < 2 or os.path.isfile(where(lib)) else words:
            out.append((name, where(name)))
    return out


def read_mtllibs(obj_path: str, names: list[str]):
    """Parse the material libraries an OBJ names (see ``mtllib_paths``).

    Returns ``([(document, mtl path), ...], warnings)``; a library that cannot be read is a warning.
    """
    from mtlstudio.mtl.document import display_text, parse

    docs, warnings = [], []
    for lib, path in mtllib_paths(obj_path, names):
        try:
            with open(path, "rb") as f:
                docs.append((parse(f.read()), path))
        except OSError as e:
            warnings.append(f"mtllib '{display_text(lib)}': cannot read ({e.strerror or e})")
    return docs, warnings
