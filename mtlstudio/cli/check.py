"""``mtlstudio check``: diagnostics of MTL files (and usd-core's validators on USD files)."""

from __future__ import annotations

import os

from mtlstudio.batch.convert import is_usd
from mtlstudio.cli.common import read_error
from mtlstudio.mtl.check import check_file
from mtlstudio.mtl.document import display_text


def add_parser(sub):
    c = sub.add_parser("check", help="report errors and warnings of MTL files",
                       description="Print diagnostics as path:line:col: severity: message [code].")
    c.add_argument("files", nargs="+", metavar="FILE")
    c.add_argument("--strict", action="store_true", help="treat warnings as errors")
    c.add_argument("--allow-outside", action="store_true",
                   help="look up texture paths that leave the MTL's folder")
    return c


def run(args) -> int:
    status = 0
    for path in args.files:
        if is_usd(path):
            status |= _check_usd(path)
            continue
        if path.lower().endswith(".obj"):
            status |= _check_obj(path, args)
            continue
        try:
            _, diags = check_file(path, allow_outside=args.allow_outside)
        except OSError as e:
            print(read_error(path, e))
            status = 1
            continue
        for d in diags:
            print(d.format(display_text(path), strict=args.strict))
            if d.is_error or args.strict:
                status = 1
    return status


def _print(path: str, diags, strict: bool) -> int:
    status = 0
    for d in diags:
        print(d.format(display_text(path), strict=strict))
        if d.is_error or strict:
            status = 1
    return status


def _check_obj(path: str, args) -> int:
    """An OBJ: its geometry, its material libraries (each checked as an MTL file) and its usemtl
    names against them."""
    from mtlstudio.geometry.obj import ObjError, parse_obj
    from mtlstudio.mtl import diagnostics as dg
    from mtlstudio.mtl.library import library_paths, usemtl_lines, why_unread
    from mtlstudio.mtl.resolver import read_input

    try:
        data = read_input(path)
        model = parse_obj(data)
    except OSError as e:
        print(read_error(path, e))
        return 1
    except ObjError as e:
        return _print(path, [dg.make("obj-error", e.message, e.line, e.col)], args.strict)
    status, names = 0, set()
    own = []
    for name, lib, why in library_paths(path, model.mtllibs, allow_outside=args.allow_outside):
        if lib is None:
            own.append(dg.make("mtllib-unread", f"mtllib '{display_text(name)}': {why_unread(why)}", 1))
            continue
        try:
            doc, diags = check_file(lib, allow_outside=args.allow_outside)
        except OSError as e:
            own.append(dg.make("mtllib-unread", f"mtllib '{display_text(name)}': {e.strerror or e}", 1))
            continue
        names |= {m.name for m in doc.materials}
        status |= _print(lib, diags, args.strict)
    for line, name in usemtl_lines(data):
        if name and name not in names:
            own.append(dg.make("usemtl-unknown", f"usemtl '{display_text(name)}' names no material of the OBJ's "
                                                 "libraries", line))
    return status | _print(path, own, args.strict)


def _check_usd(path: str) -> int:
    """usd-core's validators on a USD file, printed like MTL diagnostics."""
    if not os.path.isfile(path):
        print(f"{display_text(path)}:1:1: error: cannot read the file [io-error]")
        return 1
    from mtlstudio.usd.package import usd_message, validate

    try:
        problems = validate(path)
    except Exception as e:  # a file USD cannot open
        problems = [f"USD cannot open it: {usd_message(e)}"]
    for p in problems:
        print(f"{display_text(path)}:1:1: error: {p} [usd-validation]")
    return 1 if problems else 0
