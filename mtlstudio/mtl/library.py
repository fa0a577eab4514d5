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
from mtlstudio.mtl.lines import argument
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
        words = lib.split()
        out += [lib] if len(words) < 2 or resolver.resolve(lib).found else words
    return out


def library_paths(obj_path: str, names: list[str], *, allow_outside: bool = False) -> list[tuple[str, str | None, str]]:
    """``(name, path or None, status)`` of each library the ``mtllib`` lines name."""
    folder = os.path.dirname(os.path.abspath(obj_path))
    resolver = FileResolver(folder, allow_outside=allow_outside)
    out = []
    for name in library_names(resolver, names):
        r = resolver.resolve(name)
        path = None
        if r.status == OK:  # the path as the OBJ names it (the resolver's is the real path, links resolved)
            path = os.path.normpath(os.path.join(folder, name.replace("\\", "/")))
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


def usemtl_lines(data: bytes) -> list[tuple[int, str]]:
    """``(line number, name)`` of every ``usemtl`` line of OBJ bytes (for messages)."""
    out = []
    for n, raw in enumerate(data.split(b"\n"), 1):
        line = raw.strip().decode("utf-8", "surrogateescape")
        if line.startswith("usemtl") and (len(line) == 6 or line[6] in " \t"):
            out.append((n, argument(line[6:].strip())))
    return out
