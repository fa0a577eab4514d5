"""``mtlstudio convert``: MTL libraries to USD (usda, usdc, usdz), in batch."""

from __future__ import annotations

import os
import sys


def add_parser(sub):
    c = sub.add_parser("convert", help="convert MTL libraries to USD UsdPreviewSurface materials (usda/usdc/usdz)",
                       description="Write OUTDIR/<input stem>.<format> for each .mtl input (files, folders, globs).")
    c.add_argument("inputs", nargs="+", metavar="INPUT")
    c.add_argument("-o", "--output", required=True, metavar="OUTDIR")
    c.add_argument("--format", choices=("usda", "usdc", "usdz"), default="usda")
    c.add_argument("--jobs", type=int, default=None,
                   help="processes (default: chosen from the batch: one for a small batch, up to the cores for a "
                        "large one)")
    c.add_argument("--force", action="store_true", help="overwrite existing outputs")
    from mtlstudio.mtl.statements import ROUGHNESS_MODES

    c.add_argument("--roughness", choices=ROUGHNESS_MODES, default=None,
                   help="how Ns becomes roughness (default beckmann; blender for a file Blender wrote)")
    add_convention(c)
    from mtlstudio.batch.cluster import add_option

    add_option(c)
    c.add_argument("--allow-outside", action="store_true", help="use textures outside an MTL's folder")
    c.add_argument("--textures", choices=("reference", "copy"), default="reference",
                   help="reference: the layer names the textures where they lie (default); copy: they are copied "
                        "into OUTDIR/<stem>_textures/ so the output folder can be moved (usdz packs them anyway)")
    return c


def add_convention(parser) -> None:
    """``--convention``, shared by convert and render."""
    from mtlstudio.mtl.semantics import CONVENTIONS

    parser.add_argument("--convention", choices=CONVENTIONS, default="auto",
                        help="how the maps are meant: spec (map_Ns multiplies Ns, refl is a reflection map), "
                             "blender (Blender's OBJ exporter: map_Ns is roughness, refl is metallic, read from "
                             "the -imfchan channel) or auto (default: blender when the file's header says "
                             "Blender wrote it)")


def run(args) -> int:
    from mtlstudio.batch import convert
    from mtlstudio.batch.inputs import Progress, expand_inputs

    files, missing = expand_inputs(args.inputs)
    failed = 0
    for m in missing:
        print(f"{m}: error: no such file, folder or match", file=sys.stderr)
        failed += 1
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        print(f"mtlstudio convert: error: -o {args.output}: exists and is not a folder", file=sys.stderr)
        return 1
    os.makedirs(args.output, exist_ok=True)
    tasks, errors, notes = convert.plan(files, args.output, fmt=args.format, force=args.force,
                                        roughness=args.roughness, allow_outside=args.allow_outside,
                                        textures=args.textures, convention=args.convention)
    for e in errors:
        print(e, file=sys.stderr)
    for n in notes:
        print(f"warning: {n}", file=sys.stderr)
    failed += len(errors)
    if args.jobs is not None and args.jobs < 1:
        print(f"mtlstudio convert: error: --jobs must be 1 or more, got {args.jobs}", file=sys.stderr)
        return 2
    from mtlstudio.batch.cluster import ClusterError, scheduler_address

    jobs = args.jobs or convert.default_jobs([t.source for t in tasks])
    progress = Progress(len(tasks))
    try:
        results = convert.run(tasks, jobs, progress, scheduler=scheduler_address(args.scheduler))
    except ClusterError as e:
        progress.close()
        print(f"mtlstudio convert: error: {e}", file=sys.stderr)
        return 1
    progress.close()
    ok = 0
    for res in results:
        for m in res.messages:
            print(m, file=sys.stderr)
        ok += res.ok or res.wrote  # (a library with errors is written from what could be read, and fails)
        failed += not res.ok
    print(f"{ok} file(s) written to {args.output}" + (f", {failed} input(s) failed" if failed else ""))
    return 1 if failed else 0
