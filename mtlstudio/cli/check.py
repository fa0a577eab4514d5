"""``mtlstudio check``: diagnostics of MTL files (and usd-core's validators on USD files)."""

from __future__ import annotations

import os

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
        if path.lower().endswith((".usd", ".usda", ".usdc", ".usdz")):
            status |= _check_usd(path)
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
