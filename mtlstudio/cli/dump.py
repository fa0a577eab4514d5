"""``mtlstudio dump``: the materials and diagnostics of an MTL file as JSON."""

from __future__ import annotations

import sys

from mtlstudio.cli.common import read_error
from mtlstudio.mtl import diagnostics as dg
from mtlstudio.mtl.check import check_file
from mtlstudio.mtl.dump import document_to_json, to_bytes


def add_parser(sub):
    d = sub.add_parser("dump", help="print the materials of an MTL file as JSON")
    d.add_argument("file", metavar="FILE")
    d.add_argument("--allow-outside", action="store_true",
                   help="look up texture paths that leave the MTL's folder")
    return d


def run(args) -> int:
    try:
        doc, diags = check_file(args.file, allow_outside=args.allow_outside)
    except OSError as e:
        print(read_error(args.file, e), file=sys.stderr)
        return 1
    data = to_bytes(document_to_json(doc, diags)) + b"\n"
    out = getattr(sys.stdout, "buffer", None)
    if out is None:  # a text-only stream
        sys.stdout.write(data.decode("utf-8", "surrogateescape"))
    else:
        sys.stdout.flush()
        out.write(data)
        out.flush()
    return 1 if dg.has_errors(diags) else 0
