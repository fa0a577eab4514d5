"""``mtlstudio thumbs``: the command line of ``batch/thumbs.py`` (the same as ``mtlstudio.thumbnails``)."""

from __future__ import annotations

import os
import sys


def add_parser(sub):
    from mtlstudio.options import ThumbnailOptions, add_arguments

    t = sub.add_parser("thumbs", help="batch thumbnails of materials (.mtl) and models (.obj), contact sheets",
                       description="One image per material of each .mtl (OUTDIR/<stem>/<material>.<ext>), one "
                                   "image per .obj with its own materials (OUTDIR/<stem>.<ext>).")
    t.add_argument("inputs", nargs="+", metavar="INPUT", help=".mtl, .obj or USD files, folders or globs")
    t.add_argument("-o", "--output", dest="outdir", required=True, metavar="OUTDIR")
    add_arguments(t, ThumbnailOptions)
    return t


def run(args) -> int:
    from mtlstudio.batch.cluster import ClusterError, scheduler_address
    from mtlstudio.batch.report import Report
    from mtlstudio.batch.thumbs import run_batch
    from mtlstudio.batch.render import preview_mesh
    from mtlstudio.options import OptionError, ThumbnailOptions

    def fail(msg):
        print(f"mtlstudio thumbs: error: {msg}", file=sys.stderr)
        return 2

    try:
        opts = ThumbnailOptions.from_args(args)
    except OptionError as e:
        return fail(e.flag_message)
    if os.path.exists(args.outdir) and not os.path.isdir(args.outdir):
        print(f"mtlstudio thumbs: error: -o {args.outdir}: exists and is not a folder", file=sys.stderr)
        return 1
    try:
        preview_mesh(opts.mesh, opts.up, opts.allow_outside)
    except Exception as e:
        return fail(f"--mesh {opts.mesh}: {e.strerror if isinstance(e, OSError) and e.strerror else e}")
    try:
        result = run_batch(args.inputs, args.outdir, opts, opts.jobs, report=Report(sys.stderr),
                           scheduler=scheduler_address(opts.scheduler))
    except ClusterError as e:
        print(f"mtlstudio thumbs: error: {e}", file=sys.stderr)
        return 1
    print(f"{result.made} thumbnail(s) written to {args.outdir}"
          + (f", {result.failed} input(s) failed" if result.failed else ""))
    return result.status
