"""Run inside a Python that has Blender as a module (``pip install bpy``): import each OBJ and export
USD, timing each asset in-process.  Prints one JSON object: {path: seconds}.  Used by bench_convert.py."""

import json
import os
import sys
import time

import bpy

times = {}
out_dir = sys.argv[1]
for path in sys.argv[2:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    t = time.perf_counter()
    bpy.ops.wm.obj_import(filepath=path)
    bpy.ops.wm.usd_export(filepath=os.path.join(out_dir, os.path.splitext(os.path.basename(path))[0] + ".usda"))
    times[path] = time.perf_counter() - t
print(json.dumps(times))
