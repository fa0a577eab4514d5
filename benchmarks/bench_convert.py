"""MTL/OBJ -> USD speed, against Blender 5 as a Python module, in the same run.

* Every corpus OBJ (geometry and its materials) and a generated 10,000-material library.
* mtlstudio: ``usd.export.convert_obj`` / ``convert_document`` in-process.
* Blender: ``bpy.ops.wm.obj_import`` then ``bpy.ops.wm.usd_export``, in-process in a Python that has
  ``bpy`` (``pip install bpy``; it pins its own numpy, so give it a venv of its own and pass
  ``--blender-python PATH/bin/python``).  The library goes to Blender as an OBJ with one triangle
  per material (Blender imports materials only with geometry).
Goal (issue 4): at least 3x faster than Blender per asset.  The "USD write" column is how long
usd-core alone takes to write our finished layer (already in memory) to disk: a floor under any
converter that writes through usd-core; where it exceeds a third of Blender's time, 3x cannot be had.

Run: ``python benchmarks/bench_convert.py --blender-python /tmp/bpyvenv/bin/python [--materials 10000]``
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio import parse  # noqa: E402
from mtlstudio.usd.export import convert_document, convert_obj  # noqa: E402


def library(n: int, folder: str) -> tuple[str, str]:
    mtl = os.path.join(folder, "lib.mtl")
    obj = os.path.join(folder, "lib.obj")
    with open(mtl, "w") as f:
        for i in range(n):
            f.write(f"newmtl m{i:05d}\nKa 0.1 0.1 0.1\nKd {i % 7 / 7:.3f} 0.5 0.2\nKs 0.5 0.5 0.5\nNs {10 + i % 500}\n"
                    f"d 1\nillum 2\n\n")
    with open(obj, "w") as f:
        f.write("mtllib lib.mtl\n")
        for i in range(n):
            f.write(f"v {i} 0 0\nv {i} 1 0\nv {i} 0 1\nusemtl m{i:05d}\nf -3 -2 -1\n")
    return mtl, obj


def usd_write_time(done: str, tmp: str, fmt: str, repeat: int) -> float:
    """How long USD alone takes to write the finished layer (already in memory) to a file of this
    format: a floor under any converter that writes through usd-core, whatever it does before."""
    from pxr import Sdf

    layer = Sdf.Layer.FindOrOpen(done)
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        layer.Export(os.path.join(tmp, f"floor.{fmt}"))
        ts.append(time.perf_counter() - t)
    return min(ts)


def batch_default_vs_one(corpus: str, copies: int, repeat: int, fmt: str) -> None:
    """A batch of the corpus assets (``copies`` of each), whole process, ``mtlstudio convert`` with
    the default ``--jobs`` against ``--jobs 1`` and ``--jobs 2``, alternating, best of ``repeat``:
    the default must never be slower than one process."""
    objs = sorted(glob.glob(os.path.join(corpus, "**", "*.obj"), recursive=True))
    with tempfile.TemporaryDirectory() as tmp:
        inputs = []
        for k in range(copies):
            for path in objs:
                folder = os.path.join(tmp, f"copy{k}", os.path.basename(os.path.dirname(path)))
                if not os.path.isdir(folder):
                    shutil.copytree(os.path.dirname(path), folder)
                inputs.append(os.path.join(folder, os.path.basename(path)))
        variants = {"default": [], "--jobs 1": ["--jobs", "1"], "--jobs 2": ["--jobs", "2"]}
        best = {v: float("inf") for v in variants}
        for _ in range(repeat):
            for name, flags in variants.items():
                out = os.path.join(tmp, "out")
                shutil.rmtree(out, ignore_errors=True)
                t = time.perf_counter()
                subprocess.run([sys.executable, "-m", "mtlstudio", "convert", *inputs, "-o", out, "--format", fmt,
                                *flags], capture_output=True, check=True)
                best[name] = min(best[name], time.perf_counter() - t)
    print(f"batch of {len(inputs)} assets to {fmt}, whole process, best of {repeat} (alternating): " +
          ", ".join(f"{k} {v:.2f} s" for k, v in best.items()))
    ratio = best["default"] / best["--jobs 1"]
    print(f"default / --jobs 1: {ratio:.2f}x (goal <= 1: {'met' if ratio <= 1.05 else 'NOT met'}, 5% noise allowed)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(ROOT), "shared", "corpus"))
    ap.add_argument("--materials", type=int, default=10_000)
    ap.add_argument("--blender-python", default=None, help="a python with bpy (default: skip Blender)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per asset, both tools: the best is kept")
    ap.add_argument("--format", choices=("usdc", "usda"), default="usdc", help="the output of both tools")
    ap.add_argument("--copies", type=int, default=4, help="copies of each corpus asset in the batch measurement")
    args = ap.parse_args()
    objs = sorted(glob.glob(os.path.join(args.corpus, "**", "*.obj"), recursive=True))
    if not objs:
        sys.exit(f"no OBJ files under {args.corpus}: give --corpus (the shared corpus is ../shared/corpus)")
    batch_default_vs_one(args.corpus, args.copies, args.repeat, args.format)
    with tempfile.TemporaryDirectory() as tmp:
        mtl, lib_obj = library(args.materials, tmp)
        ours, floor = {}, {}
        for path in objs:
            ts = []
            for _ in range(args.repeat):
                t = time.perf_counter()
                convert_obj(path, os.path.join(tmp, f"ours.{args.format}"))
                ts.append(time.perf_counter() - t)
            ours[path] = min(ts)
            floor[path] = usd_write_time(os.path.join(tmp, f"ours.{args.format}"), tmp, args.format, args.repeat)
        t = time.perf_counter()
        convert_document(parse(open(mtl, "rb").read()), mtl, os.path.join(tmp, f"lib.{args.format}"))
        ours["library"] = time.perf_counter() - t
        t = time.perf_counter()
        convert_obj(lib_obj, os.path.join(tmp, f"libobj.{args.format}"))
        ours["library as OBJ"] = time.perf_counter() - t
        theirs = None
        if args.blender_python:
            out = subprocess.run([args.blender_python, os.path.join(ROOT, "benchmarks", "blender_convert.py"), tmp,
                                  args.format, str(args.repeat), *objs, lib_obj], capture_output=True, text=True)
            line = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
            if out.returncode != 0 or not line:
                print("Blender run failed:", out.stderr[-2000:])
            else:
                theirs = json.loads(line[-1])
                theirs["library as OBJ"] = theirs.pop(lib_obj)
    print(f"to {args.format}, best of {args.repeat}, in-process:")
    print(f"{'asset':32s} {'mtlstudio ms':>12s} {'Blender ms':>11s} {'speed-up':>9s} {'USD write ms':>13s} "
          f"{'Blender / 3':>11s}")
    worst, impossible = None, []
    for key in objs + ["library as OBJ", "library"]:
        o = ours[key] * 1e3
        name = os.path.basename(key) if key in objs else f"{key} ({args.materials} materials)"
        w = f"{floor[key] * 1e3:13.2f}" if key in floor else " " * 13
        if theirs and key in theirs:
            b = theirs[key] * 1e3
            worst = min(worst or 1e9, b / o)
            if key in floor and floor[key] * 1e3 > b / 3:
                impossible.append(name)
            print(f"{name:32s} {o:12.1f} {b:11.1f} {b / o:8.1f}x {w} {b / 3:11.2f}")
        else:
            print(f"{name:32s} {o:12.1f} {'':11s} {'':9s} {w}")
    if worst is not None:
        print(f"worst speed-up {worst:.1f}x (goal >= 3x: {'met' if worst >= 3 else 'NOT met'})")
    if impossible:
        print("USD's own write of the finished layer takes longer than a third of Blender's whole conversion "
              f"for: {', '.join(impossible)} (3x is out of reach there for any converter writing through usd-core)")


if __name__ == "__main__":
    main()
