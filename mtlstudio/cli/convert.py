"""``mtlstudio convert``: MTL libraries and OBJ assets to USD (usda, usdc, usdz), USD back to MTL,
in batch; the work is ``batch/convert.py``'s, the same as ``mtlstudio.to_usd``'s."""

from __future__ import annotations

import os
import sys


def add_parser(sub):
    from mtlstudio.options import ConvertOptions, add_arguments

    c = sub.add_parser("convert", help="convert MTL libraries to USD UsdPreviewSurface materials (usda/usdc/usdz)",
                       description="Write OUTDIR/<input stem>.<format> for each .mtl input (files, folders, globs).")
    c.add_argument("inputs", nargs="+", metavar="INPUT")
    c.add_argument("-o", "--output", dest="outdir", required=True, metavar="OUTDIR")
    add_arguments(c, ConvertOptions)
    return c


def run(args) -> int:
    from mtlstudio.batch.cluster import ClusterError
    from mtlstudio.batch.convert import convert_batch
    from mtlstudio.batch.report import Report
    from mtlstudio.options import ConvertOptions, OptionError

    try:
        opts = ConvertOptions.from_args(args)
    except OptionError as e:
        print(f"mtlstudio convert: error: {e.flag_message}", file=sys.stderr)
        return 2
    if os.path.exists(args.outdir) and not os.path.isdir(args.outdir):
        print(f"mtlstudio convert: error: -o {args.outdir}: exists and is not a folder", file=sys.stderr)
        return 1
    try:
        result = convert_batch(args.inputs, args.outdir, opts, report=Report(sys.stderr), progress=sys.stderr)
    except ClusterError as e:
        print(f"mtlstudio convert: error: {e}", file=sys.stderr)
        return 1
    print(f"{result.made} file(s) written to {args.outdir}" + (f", {result.failed} input(s) failed"
                                                                if result.failed else ""))
    return result.status
