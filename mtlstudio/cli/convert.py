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
    c.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)")
    c.add_argument("--force", action="store_true", help="overwrite existing outputs")
    from mtlstudio.mtl.statements import ROUGHNESS_MODES

    c.add_argument("--roughness", choices=ROUGHNESS_MODES, default="beckmann",
                   help="how Ns becomes roughness (default beckmann)")
    c.add_argument("--allow-outside", action="store_true", help="use textures outside an MTL's folder")
    return c


def _one(task):
    """Convert one input (in a worker): (input, output, ok, messages)."""
    path, out, fmt, roughness, allow_outside = task
    from mtlstudio.mtl.check import check_file
    from mtlstudio.mtl.document import display_text
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.usd.export import convert_document, package_usdz, validate

    from mtlstudio.geometry.obj import ObjError
    from mtlstudio.usd.export import convert_obj

    where = display_text(path)
    msgs = []
    if path.lower().endswith((".usd", ".usda", ".usdc", ".usdz")):
        from mtlstudio.usd.importer import usd_to_mtl

        try:
            warnings = usd_to_mtl(path, out, roughness=roughness)
        except Exception as e:  # a file USD cannot open
            return path, out, False, [f"{where}: error: {str(e).strip().splitlines()[-1] if str(e).strip() else e}"]
        return path, out, True, [f"{where}: warning: {w}" for w in warnings]
    if path.lower().endswith(".obj"):
        def write(target):
            return convert_obj(path, target, roughness=roughness, allow_outside=allow_outside, usdz=fmt == "usdz")
    else:
        try:
            doc, diags = check_file(path, allow_outside=allow_outside)
        except OSError as e:
            return path, out, False, [f"{where}:1:1: error: cannot read the file: {e.strerror or e}"]
        errors = [d for d in diags if d.is_error]
        if errors:
            return path, out, False, [d.format(where) for d in errors]
        if not doc.materials:
            return path, out, False, [f"{where}: error: the file defines no material"]
        resolver = FileResolver(os.path.dirname(os.path.abspath(path)), allow_outside=allow_outside)

        def write(target):
            return convert_document(doc, path, target, resolver=resolver, roughness=roughness, usdz=fmt == "usdz")
    try:
        if fmt == "usdz":
            import tempfile

            with tempfile.TemporaryDirectory(dir=os.path.dirname(os.path.abspath(out))) as tmp:
                staged = os.path.join(tmp, os.path.splitext(os.path.basename(out))[0] + ".usdc")
                report = write(staged)
                package_usdz(staged, out)
        else:
            report = write(out)
        problems = validate(out)
    except ObjError as e:
        return path, out, False, [f"{where}:{e.line}:{e.col}: error: {e.message}"]
    except OSError as e:
        return path, out, False, [f"{where}: error: {e}"]
    except Exception as e:  # USD raises Tf errors of many kinds
        return path, out, False, [f"{where}: error: {str(e).strip().splitlines()[-1] if str(e).strip() else e}"]
    msgs += [f"{where}: warning: {w}" for w in report.warnings]
    kept = {k: v for k, v in report.kept.items() if v}
    if kept:
        msgs.append(f"{where}: note: kept in customData (UsdPreviewSurface has no input for them): " + "; ".join(
            f"{m}: {', '.join(v)}" for m, v in kept.items()))
    if problems:
        return path, out, False, msgs + [f"{display_text(out)}: error: {p} [usd-validation]" for p in problems]
    return path, out, True, msgs


def run(args) -> int:
    from mtlstudio.batch.inputs import Progress, expand_inputs
    from mtlstudio.fileio import next_free, safe_name

    files, missing = expand_inputs(args.inputs)
    failed = 0
    for m in missing:
        print(f"{m}: error: no such file, folder or match", file=sys.stderr)
        failed += 1
    os.makedirs(args.output, exist_ok=True)
    tasks, taken = [], set()
    for f in files:
        name = next_free(safe_name(os.path.splitext(os.path.basename(f))[0]), taken)
        taken.add(name.lower())
        is_usd = f.lower().endswith((".usd", ".usda", ".usdc", ".usdz"))
        out = os.path.join(args.output, f"{name}.{'mtl' if is_usd else args.format}")  # USD comes back as MTL
        if os.path.exists(out) and not args.force:
            print(f"{out}: error: exists (use --force to overwrite)", file=sys.stderr)
            failed += 1
            continue
        tasks.append((f, out, args.format, args.roughness, args.allow_outside))
    progress = Progress(len(tasks))
    results = []
    if args.jobs > 1 and len(tasks) > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(min(args.jobs, len(tasks))) as pool:
            for res in pool.imap(_one, tasks):
                results.append(res)
                progress.step(os.path.basename(res[1]))
    else:
        for t in tasks:
            results.append(_one(t))
            progress.step(os.path.basename(t[1]))
    progress.close()
    ok = 0
    for path, out, good, msgs in results:
        for m in msgs:
            print(m, file=sys.stderr)
        ok += good
        failed += not good
    print(f"{ok} file(s) written to {args.output}" + (f", {failed} input(s) failed" if failed else ""))
    return 1 if failed else 0
