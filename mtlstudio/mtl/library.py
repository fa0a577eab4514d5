"""The material libraries an OBJ names (``mtllib``), found and read through the ``FileResolver``, so
the same containment holds for libraries as for textures: a library outside the OBJ's folder, a
FIFO or a device is not read unless allowed.

``mtllib a.mtl b.mtl`` names two files (the OBJ spec) unless ``a.mtl b.mtl`` is itself a file (a
name with a space, as Blender writes it); ``\\`` is read as ``/``.
"""

from __future__ import annotations

import os
import re

from mtlstudio.mtl.document import Document, display_text, parse
from mtlstudio.mtl.lines import argument, brief
from mtlstudio.mtl.resolver import MISSING, NOT_FILE, OK, OUTSIDE, FileResolver, read_input

_UNREAD = {MISSING: "cannot read (No such file or directory)", NOT_FILE: "cannot read (not a regular file)",
           OUTSIDE: "it leaves the OBJ's folder; it is not read (use --allow-outside to read it)"}


def why_unread(status: str) -> str:
    """Why a library of that resolver status is not read, in a few words."""
    return _UNREAD.get(status, f"cannot read ({status})")


def library_names(resolver: FileResolver, names: list[str]) -> list[str]:
    """The library file names of an OBJ's ``mtllib`` lines (see the module's note on spaces); a
    backslash before a space escapes it (``mtllib a\\ b.mtl c.mtl``: "a b.mtl" and "c.mtl", as
    tinyobjloader reads it)."""
    out = []
    for lib in names:
        if "\\ " in lib:
            out += [w.replace("\\ ", " ") for w in re.split(r"(?<!\\)\s+", lib) if w]
            continue
        out += _split_names(resolver, lib)
    return out


#: an mtllib line of more words than this is split at every blank (no search for names with spaces)
MAX_WORDS_SEARCHED = 24


def _split_names(resolver: FileResolver, lib: str) -> list[str]:
    """The file names an ``mtllib`` line's words stand for: the split whose parts (runs of words,
    their blanks kept) leave the fewest names that are not files, then the most files read.  So
    ``a.mtl b.mtl`` is two files when both are there, ``my lib.mtl`` one when it is (Blender writes
    names with spaces unescaped), ``c.mtl a.mtl`` with only a.mtl there reads a.mtl, and a line
    whose words name nothing is one missing name, not one per word."""
    spans = [m.span() for m in re.finditer(r"\S+", lib)]
    if len(spans) < 2:
        return [lib] if lib else []
    if len(spans) > MAX_WORDS_SEARCHED:
        return [lib[a:b] for a, b in spans]
    found: dict = {}

    def missing(i: int, j: int) -> int:  # 1 when words i..j-1 together name no file
        key = (i, j)
        if key not in found:
            found[key] = 0 if resolver.resolve(lib[spans[i][0]:spans[j - 1][1]]).found else 1
        return found[key]

    n = len(spans)
    best: list = [(0, 0, [])] + [None] * n  # best[j]: (missing, parts, [(i, j)...]) of the first j words
    for j in range(1, n + 1):
        best[j] = min(((best[i][0] + missing(i, j), best[i][1] + 1, best[i][2] + [(i, j)]) for i in range(j)),
                      key=lambda t: (t[0], -t[1]))
    return [lib[spans[i][0]:spans[j - 1][1]] for i, j in best[n][2]]


def library_paths(obj_path: str, names: list[str], *, allow_outside: bool = False) -> list[tuple[str, str | None, str]]:
    """``(name, path or None, status)`` of each library the ``mtllib`` lines name; a library the OBJ
    reads is named the way the OBJ was (relative to where it was named from when it was)."""
    folder = os.path.dirname(os.path.abspath(obj_path))
    shown = os.path.dirname(obj_path)  # (the user's way of naming the OBJ's folder)
    resolver = FileResolver(folder, allow_outside=allow_outside)
    out = []
    for name in library_names(resolver, names):
        r = resolver.resolve(name)
        path = None
        if r.status == OK:  # the path as the OBJ names it (the resolver's is the real path, links resolved)
            path = os.path.normpath(os.path.join(shown, name.replace("\\", "/")))
        elif r.found:
            path = r.path
        out.append((name, path, r.status))
    return out


def read_mtllibs(obj_path: str, names: list[str], *, allow_outside: bool = False
                 ) -> tuple[list[tuple[Document, str]], list[str]]:
    """Parse the material libraries an OBJ names, each once however often it is named.

    Returns ``([(document, mtl path), ...], warnings)``; a library that cannot be read is a warning.
    """
    docs, warnings = [], []
    seen: set = set()
    for name, path, status in library_paths(obj_path, dict.fromkeys(names), allow_outside=allow_outside):
        if path is not None and os.path.realpath(path) in seen:
            continue
        seen.add(os.path.realpath(path) if path is not None else None)
        if path is None:
            warnings.append(f"mtllib '{display_text(name)}': " + why_unread(status))
            continue
        try:
            docs.append((parse(read_input(path)), path))
        except OSError as e:
            warnings.append(f"mtllib '{display_text(name)}': cannot read ({e.strerror or e})")
    return docs, warnings


def unbound_words(unread: list[str], unbound: list[str], each: str) -> list[str]:
    """The messages about libraries not read (``unread``) and ``usemtl`` names no library defines:
    when a library was not read, the names may be its own, so the first library's message says how
    many are left unbound instead of one message per name (a missing library of 253 materials is one
    line, not 254); otherwise one message per name, ``usemtl 'x' <each>``."""
    if unread:
        more = f" ({len(unbound)} usemtl name(s) left unbound)" if unbound else ""
        return [unread[0] + more, *unread[1:]]
    return [f"usemtl '{brief(display_text(name))}' {each}" for name in unbound]


def mtllib_lines(data: bytes) -> list[tuple[int, int, str]]:
    """``(line number, column of the name, names)`` of every ``mtllib`` line of OBJ bytes."""
    out = []
    for n, raw in enumerate(data.split(b"\n"), 1):
        text = raw.decode("utf-8", "surrogateescape")
        line = text.lstrip()
        if line.startswith("mtllib") and len(line) > 6 and line[6] in " \t":
            rest = line[6:]
            col = len(text) - len(line) + 6 + (len(rest) - len(rest.lstrip())) + 1
            out.append((n, col, argument(rest.strip())))
    return out


def usemtl_lines(data: bytes) -> list[tuple[int, str]]:
    """``(line number, name)`` of every ``usemtl`` line of OBJ bytes (for messages)."""
    out = []
    for n, raw in enumerate(data.split(b"\n"), 1):
        line = raw.strip().decode("utf-8", "surrogateescape")
        if line.startswith("usemtl") and (len(line) == 6 or line[6] in " \t"):
            out.append((n, argument(line[6:].strip())))
    return out
