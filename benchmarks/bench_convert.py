"""MTL/OBJ -> USD speed against Blender 5.0.1 (``bpy``), in the same run, alternating (ABAB) with the
same best-of-N for both.  Three ratios (issue "batches at studio scale"):

1. **Whole process, one asset**: ``mtlstudio convert X.obj`` against a Python that imports bpy and
   converts X, each timed from outside; beside it the time of ``python -c "from pxr import Usd,
   UsdShade, Sdf"`` (goal: a small conversion within 1.5x of that import), for the OBJ assets and
   for the corpus's material libraries alone (an OBJ needs numpy, a library does not).
2. **In-process, per asset**: ``batch.convert.convert_one`` (parse, author, write, validate)
   against Blender's ``wm.obj_import`` + ``wm.usd_export`` in a Blender process kept running
   (``blender_convert.py serve``), one of ours then one of theirs (goal: >= 1.5x on every asset).
3. **A batch, whole process, default flags**: ``mtlstudio convert`` of ``--copies`` copies of every
   corpus asset against Blender converting the same assets in one process (goal: >= 4x).
   Also the default ``--jobs`` against ``--jobs 1`` (issue 10: the default is never slower).

Blender needs a venv of its own (it pins its own numpy): ``python -m venv /tmp/bpy && /tmp/bpy/bin/pip
install bpy==5.0.1``; pass ``--blender-python /tmp/bpy/bin/python``.  Without it only our side runs.
The corpus is ``../shared/corpus`` (or ``--corpus`` / ``$MTLSTUDIO_CORPUS``); without it this fails.

Run: ``python benchmarks/bench_convert.py --blender-python /tmp/bpy/bin/python [--repeat 3]``
"""

from __future__ import annotations

import argparse
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.batch.convert import Task, convert_one  # noqa: E402

BLENDER_SCRIPT = os.path.join(ROOT, "benchmarks", "blender_convert.py")


def library_obj(n: int, folder: str) -> str:
    """A generated asset: n materials, one triangle each."""
    with open(os.path.join(folder, "lib.mtl"), "w") as f:
        for i in range(n):
            f.write(f"newmtl m{i:05d}\nKa 0.1 0.1 0.1\nKd {i % 7 / 7:.3f} 0.5 0.2\nKs 0.5 0.5 0.5\n"
                    f"Ns {10 + i % 500}\nd 1\nillum 2\n\n")
    obj = os.path.join(folder, "lib.obj")
    with open(obj, "w") as f:
        f.write("mtllib lib.mtl\n")
        for i in range(n):
            f.write(f"v {i} 0 0\nv {i} 1 0\nv {i} 0 1\nusemtl m{i:05d}\nf -3 -2 -1\n")
    return obj


def timed(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, capture_output=True, check=True)
    return time.perf_counter() - t


class Blender:
    """A Blender process kept running, converting one asset per request."""

    def __init__(self, python: str):
        self.p = subprocess.Popen([python, BLENDER_SCRIPT, "serve"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True)
        while self.p.stdout.readline().strip() != "ready":
            if self.p.poll() is not None:
                sys.exit("bench_convert: error: the Blender process did not start (is bpy installed there?)")

    def convert(self, obj: str, out: str) -> float:
        self.p.stdin.write(f"{obj}\t{out}\n")
        self.p.stdin.flush()
        while True:  # (Blender prints warnings of its own on standard output)
            line = self.p.stdout.readline()
            if not line:
                sys.exit("bench_convert: error: the Blender process stopped")
            if line.startswith("seconds "):
                return float(line.split()[1])

    def close(self):
        self.p.stdin.close()
        self.p.wait()


def ours_in_process(obj: str, out: str, fmt: str) -> float:
    t = time.perf_counter()
    r = convert_one(Task.of(obj, out, format=fmt, force=True))
    dt = time.perf_counter() - t
    assert r.ok, r.messages
    return dt


def in_process(objs: list[str], blender: Blender | None, tmp: str, fmt: str, repeat: int) -> None:
    best = {o: [float("inf"), float("inf")] for o in objs}
    for _ in range(repeat):
        for o in objs:  # ABAB: one of ours, one of Blender's, asset by asset
            best[o][0] = min(best[o][0], ours_in_process(o, os.path.join(tmp, f"ours.{fmt}"), fmt))
            if blender is not None:
                best[o][1] = min(best[o][1], blender.convert(o, os.path.join(tmp, f"theirs.{fmt}")))
    print(f"\n2. in-process, per asset, to {fmt}, best of {repeat} (alternating; ours includes validation):")
    print(f"{'asset':34s} {'mtlstudio ms':>12s} {'Blender ms':>11s} {'speed-up':>9s}")
    worst = None
    for o in objs:
        a, b = best[o][0] * 1e3, best[o][1] * 1e3
        name = os.path.basename(o) if not o.endswith("lib.obj") else "generated library (one OBJ)"
        if blender is not None:
            worst = min(worst or 1e9, b / a)
            print(f"{name:34s} {a:12.1f} {b:11.1f} {b / a:8.2f}x")
        else:
            print(f"{name:34s} {a:12.1f}")
    if worst is not None:
        print(f"worst in-process speed-up {worst:.2f}x (goal >= 1.5x: {'met' if worst >= 1.5 else 'NOT met'})")


def whole_process(objs: list[str], mtls: list[str], blender_py: str | None, tmp: str, fmt: str,
                  repeat: int) -> None:
    """``mtlstudio convert`` of one asset against Blender converting it, each a process of its own;
    a material library alone (what mtlstudio converts most: Blender has no MTL-only import) only
    against the ``pxr`` import."""
    me = [sys.executable, "-m", "mtlstudio", "convert"]
    imp = min(timed([sys.executable, "-c", "from pxr import Usd, UsdShade, Sdf"]) for _ in range(repeat))
    print(f"\n1. whole process, one asset, to {fmt}, best of {repeat} (alternating); "
          f"`from pxr import Usd, UsdShade, Sdf` alone: {imp * 1e3:.0f} ms")
    print(f"{'asset':34s} {'mtlstudio ms':>12s} {'Blender ms':>11s} {'speed-up':>9s} {'/ pxr import':>12s}")
    worst, small = None, {}
    for o in objs + mtls:
        a = b = float("inf")
        obj = o.endswith(".obj")
        for _ in range(repeat):
            out = os.path.join(tmp, "whole")
            shutil.rmtree(out, ignore_errors=True)
            a = min(a, timed(me + [o, "-o", out, "--format", fmt, "--force"]))
            if blender_py and obj:
                os.makedirs(out, exist_ok=True)
                b = min(b, timed([blender_py, BLENDER_SCRIPT, "batch", out, fmt, o]))
        kind = "OBJ asset" if obj else "MTL library"
        small[kind] = min(small.get(kind, a), a)
        line = f"{os.path.basename(o):34s} {a * 1e3:12.0f}"
        if blender_py and obj:
            worst = min(worst or 1e9, b / a)
            line += f" {b * 1e3:11.0f} {b / a:8.2f}x"
        else:
            line += " " * 21
        print(line + f" {a / imp:11.2f}x")
    for kind, t in small.items():
        print(f"smallest conversion of an {kind} / pxr import: {t / imp:.2f}x (goal <= 1.5x: "
              f"{'met' if t / imp <= 1.5 else 'NOT met'})")
    if worst is not None:
        print(f"worst whole-process speed-up against Blender {worst:.2f}x")


def batch(objs: list[str], blender_py: str | None, tmp: str, fmt: str, repeat: int, copies: int) -> None:
    inputs = []
    for k in range(copies):
        for path in objs:
            folder = os.path.join(tmp, f"copy{k}", os.path.basename(os.path.dirname(path)))
            if not os.path.isdir(folder):
                shutil.copytree(os.path.dirname(path), folder)
            inputs.append(os.path.join(folder, os.path.basename(path)))
    me = [sys.executable, "-m", "mtlstudio", "convert", *inputs, "--format", fmt]
    variants = {"default": [], "--jobs 1": ["--jobs", "1"]}
    best = {v: float("inf") for v in [*variants, "Blender"]}
    out = os.path.join(tmp, "batch")
    for _ in range(repeat):
        for name, flags in variants.items():
            shutil.rmtree(out, ignore_errors=True)
            best[name] = min(best[name], timed(me + ["-o", out, *flags]))
        if blender_py:
            shutil.rmtree(out, ignore_errors=True)
            os.makedirs(out)
            best["Blender"] = min(best["Blender"], timed([blender_py, BLENDER_SCRIPT, "batch", out, fmt, *inputs]))
    print(f"\n3. a batch of {len(inputs)} assets to {fmt}, whole process, best of {repeat} (alternating): "
          + ", ".join(f"{k} {v:.2f} s" for k, v in best.items() if v < float("inf")))
    ratio = best["default"] / best["--jobs 1"]
    print(f"default / --jobs 1: {ratio:.2f}x (goal <= 1: {'met' if ratio <= 1.05 else 'NOT met'}, 5% noise allowed)")
    if blender_py:
        r = best["Blender"] / best["default"]
        print(f"Blender / mtlstudio (default flags): {r:.2f}x (goal >= 4x: {'met' if r >= 4 else 'NOT met'})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=os.environ.get("MTLSTUDIO_CORPUS",
                                                       os.path.join(os.path.dirname(ROOT), "shared", "corpus")))
    ap.add_argument("--materials", type=int, default=2000, help="materials of the generated asset (default 2000)")
    ap.add_argument("--blender-python", default=None, help="a python with bpy (default: only our side runs)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per measurement, both tools: the best is kept")
    ap.add_argument("--format", choices=("usdc", "usda"), default="usdc", help="the output of both tools")
    ap.add_argument("--copies", type=int, default=5, help="copies of each corpus asset in the batch (default 5)")
    args = ap.parse_args()
    objs = sorted(glob.glob(os.path.join(args.corpus, "**", "*.obj"), recursive=True))
    mtls = sorted(glob.glob(os.path.join(args.corpus, "**", "*.mtl"), recursive=True))
    if not objs:
        sys.exit(f"bench_convert: error: no OBJ files under {args.corpus}: give --corpus (the shared corpus is "
                 "../shared/corpus)")
    if args.blender_python and not os.path.exists(args.blender_python):
        sys.exit(f"bench_convert: error: --blender-python {args.blender_python} does not exist")
    with tempfile.TemporaryDirectory() as tmp:
        whole_process(objs, mtls, args.blender_python, tmp, args.format, args.repeat)
        blender = Blender(args.blender_python) if args.blender_python else None
        try:
            in_process(objs + [library_obj(args.materials, tmp)], blender, tmp, args.format, args.repeat)
        finally:
            if blender is not None:
                blender.close()
        batch(objs, args.blender_python, tmp, args.format, args.repeat, args.copies)


if __name__ == "__main__":
    main()
