"""What ``mtlstudio check`` and ``mtlstudio.check`` find in a file, by its kind: an MTL's text and
texture look-ups; an OBJ's geometry, each library it names (checked as an MTL) and its ``usemtl``
names against them; a USD file's usd-core validators.  Every ``Diagnostic`` names its ``path``."""

from __future__ import annotations

import os
from dataclasses import replace

from mtlstudio import kinds
from mtlstudio.mtl import diagnostics as dg
from mtlstudio.mtl.diagnostics import Diagnostic
from mtlstudio.mtl.document import display_text


def check_path(path: str, *, allow_outside: bool = False) -> list[Diagnostic]:
    """The diagnostics of one file.  Raises ``OSError`` when the file itself cannot be read."""
    kind, why_not = kinds.accepted("check", path)
    if why_not:
        return [Diagnostic(dg.ERROR, "wrong-kind", why_not, 1, 1, path)]
    if kind == kinds.USD:
        return check_usd(path)
    if kind == kinds.OBJ:
        return check_obj(path, allow_outside=allow_outside)
    from mtlstudio.mtl.check import check_file

    _, diags = check_file(path, allow_outside=allow_outside)
    return [replace(d, path=path) for d in diags]


def check_obj(path: str, *, allow_outside: bool = False) -> list[Diagnostic]:
    """An OBJ's findings: each library's first (its path as the OBJ names it, relative to the OBJ's
    folder), then the OBJ's own (libraries not read, ``usemtl`` names none of them defines)."""
    from mtlstudio.geometry.obj import ObjError, parse_obj
    from mtlstudio.mtl.check import check_file
    from mtlstudio.mtl.library import library_paths, usemtl_lines, why_unread
    from mtlstudio.mtl.resolver import read_input

    data = read_input(path)
    try:
        model = parse_obj(data)
    except ObjError as e:
        return [replace(dg.make("obj-error", e.message, e.line, e.col), path=path)]
    found, own, names = [], [], set()
    for name, lib, why in library_paths(path, model.mtllibs, allow_outside=allow_outside):
        if lib is None:
            own.append(dg.make("mtllib-unread", f"mtllib '{display_text(name)}': {why_unread(why)}", 1))
            continue
        try:
            doc, diags = check_file(lib, allow_outside=allow_outside)
        except OSError as e:
            own.append(dg.make("mtllib-unread", f"mtllib '{display_text(name)}': {e.strerror or e}", 1))
            continue
        names |= {m.name for m in doc.materials}
        found += [replace(d, path=lib) for d in diags]
    for line, name in usemtl_lines(data):
        if name and name not in names:
            own.append(dg.make("usemtl-unknown", f"usemtl '{display_text(name)}' names no material of the OBJ's "
                                                 "libraries", line))
    return found + [replace(d, path=path) for d in own]


def check_usd(path: str) -> list[Diagnostic]:
    """usd-core's validators on a USD file, one error each; a file usd-core cannot open is one."""
    if not os.path.isfile(path):
        raise FileNotFoundError(2, "No such file or directory", path)
    from mtlstudio.usd.package import usd_message, validate

    try:
        problems = validate(path)
    except Exception as e:  # a file USD cannot open
        problems = [f"USD cannot open it: {usd_message(e)}"]
    return [Diagnostic(dg.ERROR, "usd-validation", p, 1, 1, path) for p in problems]
