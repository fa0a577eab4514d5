"""Run inside a Python that has Blender as a module (``pip install bpy``): import each OBJ and export
USD, timing each asset in-process (best of ``REPEAT`` runs, each from Blender's empty factory
scene).  Prints one JSON object: {path: seconds}.  Used by bench_convert.py.

Usage: python blender_convert.py OUT_DIR EXT REPEAT OBJ...   (EXT: usda or usdc)"""

import json
import os
import sys
import time

import bpy

times = {}
out_dir, ext, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
for path in sys.argv[4:]:
    best = None
    for _ in range(repeat):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        t = time.perf_counter()
        bpy.ops.wm.obj_import(filepath=path)
        bpy.ops.wm.usd_export(filepath=os.path.join(out_dir, os.path.splitext(os.path.basename(path))[0] + "." + ext))
        dt = time.perf_counter() - t
        best = dt if best is None else min(best, dt)
    times[path] = best
print(json.dumps(times))
