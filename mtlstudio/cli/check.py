"""``mtlstudio check``: diagnostics of MTL files (and usd-core's validators on USD files)."""

from __future__ import annotations

from mtlstudio import kinds
from mtlstudio.cli.common import read_error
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
    from mtlstudio.batch.check import check_path

    status = 0
    for path in args.files:
        try:
            diags = check_path(path, allow_outside=args.allow_outside)
        except OSError as e:
            usd = kinds.kind_of(path) == kinds.USD  # (usd-core's reader says no more than that)
            print(f"{display_text(path)}:1:1: error: cannot read the file [io-error]" if usd else read_error(path, e))
            status = 1
            continue
        for d in diags:
            print(d.format(display_text(d.path), strict=args.strict))
            if d.is_error or args.strict:
                status = 1
    return status
