"""Blender's side of bench_convert.py; run inside a Python that has Blender as a module
(``pip install bpy==5.0.1``, in a venv of its own: it pins its own numpy).

* ``python blender_convert.py serve``: reads ``OBJ OUT`` lines (tab-separated) on standard input,
  converts each in-process (Blender's empty factory scene, ``wm.obj_import`` then ``wm.usd_export``)
  and answers each with the seconds it took, so that the benchmark can alternate one of ours and
  one of Blender's (ABAB).
* ``python blender_convert.py batch OUT_DIR EXT OBJ...``: every OBJ in this one process (what a
  pipeline script calling Blender does), for timing the whole process from outside; with one OBJ,
  the whole-process time of one asset."""

import os
import sys
import time

import bpy


def convert(obj: str, out: str) -> float:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    t = time.perf_counter()
    bpy.ops.wm.obj_import(filepath=obj)
    bpy.ops.wm.usd_export(filepath=out)
    return time.perf_counter() - t


if sys.argv[1] == "serve":
    print("ready", flush=True)
    for line in sys.stdin:
        obj, out = line.rstrip("\n").split("\t")
        print(f"seconds {convert(obj, out):.9f}", flush=True)  # (Blender prints its own lines too)
elif sys.argv[1] == "batch":
    out_dir, ext = sys.argv[2], sys.argv[3]
    for i, obj in enumerate(sys.argv[4:]):
        convert(obj, os.path.join(out_dir, f"{i:05d}_{os.path.splitext(os.path.basename(obj))[0]}.{ext}"))
