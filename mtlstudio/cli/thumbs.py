"""``mtlstudio thumbs``: the command line of ``thumbs.py``."""

from __future__ import annotations

import os
import sys


def add_parser(sub):
    t = sub.add_parser("thumbs", help="batch thumbnails of materials (.mtl) and models (.obj), contact sheets",
                       description="One image per material of each .mtl (OUTDIR/<stem>/<material>.<ext>), one "
                                   "image per .obj with its own materials (OUTDIR/<stem>.<ext>).")
    t.add_argument("inputs", nargs="+", metavar="INPUT", help=".mtl or .obj files, folders or globs")
    t.add_argument("-o", "--output", required=True, metavar="OUTDIR")
    t.add_argument("--size", type=int, default=256, help="thumbnail size in pixels (default 256)")
    t.add_argument("--mesh", default="sphere", help="sphere, cube, plane or PATH.obj for materials (default sphere)")
    t.add_argument("--jobs", type=int, default=None,
                   help="processes rendering at once: this one and N-1 workers (default: chosen from the batch: "
                        "one for a small batch, up to the cores for a large one)")
    t.add_argument("--sheet", action="store_true", help="also write OUTDIR/<stem>.<ext>, a labelled contact sheet")
    t.add_argument("--format", choices=("png", "jpg", "exr", "tif"), default="png")
    t.add_argument("--light", action="append", default=[], metavar="SPEC", help="as in `render` (default: studio rig)")
    t.add_argument("--ambient", default=None, metavar="R,G,B", help="as in `render` (default 0.1,0.1,0.1)")
    t.add_argument("--msaa", type=int, choices=(1, 2, 4, 8), default=1,
                   help="samples per pixel (default 1; 4 gives smoother edges at about 2.5x the time)")
    t.add_argument("--allow-outside", action="store_true", help="read textures outside an MTL's folder")
    t.add_argument("--model", choices=("blinn-phong", "usdpreviewsurface"), default="blinn-phong",
                   help="material thumbnails with the Blinn-Phong preview (default) or as the exported USD "
                        "looks (usdpreviewsurface); model thumbnails use Blinn-Phong")
    from mtlstudio.batch.cluster import add_option

    add_option(t)
    return t


def run(args) -> int:
    from mtlstudio.geometry.model import get_mesh
    from mtlstudio.preview.scene import DEFAULT_AMBIENT, SpecError, parse_light, parse_vec3
    from mtlstudio.batch.thumbs import Options, run_batch

    def fail(msg):
        print(f"mtlstudio thumbs: error: {msg}", file=sys.stderr)
        return 2

    try:
        lights = tuple(parse_light(s) for s in args.light)
        ambient = parse_vec3(args.ambient, "--ambient") if args.ambient else DEFAULT_AMBIENT
    except SpecError as e:
        return fail(str(e))
    if not 8 <= args.size <= 8192:
        return fail(f"--size must be 8..8192, got {args.size}")
    if args.jobs is not None and args.jobs < 1:
        return fail(f"--jobs must be 1 or more, got {args.jobs}")
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        print(f"mtlstudio thumbs: error: -o {args.output}: exists and is not a folder", file=sys.stderr)
        return 1
    try:
        get_mesh(args.mesh)
    except Exception as e:
        return fail(f"--mesh {args.mesh}: {e}")
    opts = Options(size=args.size, mesh=args.mesh if args.mesh in ("sphere", "cube", "plane")
                   else os.path.abspath(args.mesh), fmt=args.format, sheet=args.sheet, lights=lights,
                   ambient=ambient, msaa=args.msaa, allow_outside=args.allow_outside, model=args.model)
    from mtlstudio.batch.cluster import ClusterError, scheduler_address

    scheduler = scheduler_address(args.scheduler)
    try:
        return run_batch(args.inputs, args.output, opts, args.jobs, scheduler=scheduler)
    except ClusterError as e:
        print(f"mtlstudio thumbs: error: {e}", file=sys.stderr)
        return 1
