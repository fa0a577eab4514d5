"""Blender's own USD back to MTL: every corpus OBJ imported by Blender 5.0.1 (``wm.obj_import``) and
exported to USD (``wm.usd_export``, Blender's defaults), then ``mtlstudio convert X.usda`` back to
MTL; each material's Ks and Ns against the library Blender read (issue "any USD asset in": within
1 %).  Also each file's conversion must succeed (12 of 45 ordinary assets once failed).

Blender needs a venv of its own: ``python -m venv /tmp/bpy && /tmp/bpy/bin/pip install bpy==5.0.1``.

Run: ``python benchmarks/blender_roundtrip.py --blender-python /tmp/bpy/bin/python [--corpus DIR]``
"""

from __future__ import annotations

import argparse
import glob
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.mtl.document import display_text, parse  # noqa: E402

BLENDER_SCRIPT = os.path.join(ROOT, "benchmarks", "blender_convert.py")


def _materials(path: str) -> dict:
    with open(path, "rb") as f:
        return {m.name: m for m in parse(f.read()).materials}


def _libraries(obj: str) -> dict:
    """The materials of an OBJ's mtllibs (the first definition of a name), as Blender reads them."""
    from mtlstudio.geometry.obj import scan_statements
    from mtlstudio.mtl.library import library_paths

    with open(obj, "rb") as f:
        libs = scan_statements(f.read(), b"mtllib")
    out: dict = {}
    for _, path, _ in library_paths(obj, libs):
        if path is not None:
            for name, m in _materials(path).items():
                out.setdefault(name, m)
    return out


def _value(m, key):
    v = m.get(key) if key in m else None
    if v is None:
        return None
    return sum(v.values) / 3 if hasattr(v, "values") else float(v)


def compare(obj: str, back: str) -> list:
    """``[(material, key, ours, blender read, relative error)]`` for Ks (its mean: Blender's Specular
    is one number) and Ns of each material both sides have; Ns of 1000 or more is Blender's
    roughness 0 (kept out: Blender clamps it)."""
    from pxr import Tf

    before, after = _libraries(obj), _materials(back)
    rows = []
    for name, m in before.items():
        # (Blender names a material's prim by the name made a USD identifier: male-02.JP is male_02_JP)
        b = after.get(name) or after.get(Tf.MakeValidIdentifier(display_text(name)))
        if b is None:
            continue
        for key in ("Ks", "Ns"):
            want, got = _value(m, key), _value(b, key)
            if want is None or (key == "Ns" and want >= 1000.0):
                continue
            err = abs((got if got is not None else 0.0) - want) / max(abs(want), 1e-6)
            rows.append((name, key, got, want, err))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--blender-python", required=True)
    ap.add_argument("--corpus", default=os.environ.get("MTLSTUDIO_CORPUS",
                                                       os.path.join(os.path.dirname(ROOT), "shared", "corpus")))
    args = ap.parse_args()
    objs = sorted(glob.glob(os.path.join(args.corpus, "**", "*.obj"), recursive=True))
    objs.append(os.path.join(ROOT, "samples", "studio_scene.obj"))
    if len(objs) == 1:
        sys.exit(f"no OBJ files under {args.corpus}: give --corpus")
    worst, failed, n = 0.0, [], 0
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([args.blender_python, BLENDER_SCRIPT, "batch", tmp, "usda", *objs], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for i, obj in enumerate(objs):
            usda = os.path.join(tmp, f"{i:05d}_{os.path.splitext(os.path.basename(obj))[0]}.usda")
            r = subprocess.run([sys.executable, "-m", "mtlstudio", "convert", usda, "-o", os.path.join(tmp, "back")],
                               capture_output=True, text=True)
            if r.returncode != 0:
                failed.append((obj, r.stderr.strip().splitlines()[-1:]))
                continue
            rows = compare(obj, os.path.join(tmp, "back", os.path.basename(usda)[:-5] + ".mtl"))
            n += len(rows)
            bad = [r for r in rows if r[4] > 0.01]
            worst = max([worst] + [r[4] for r in rows])
            print(f"{os.path.basename(obj):30s} {len(rows):4d} values, {len(bad)} off by more than 1%"
                  + "".join(f"\n    {m} {k}: {g} (Blender read {w}, {e:.1%})" for m, k, g, w, e in bad[:5]))
    print(f"{len(objs) - len(failed)} of {len(objs)} Blender USD files converted back; {n} Ks / Ns values, worst "
          f"{worst:.2%} (goal within 1%: {'met' if worst <= 0.01 and not failed else 'NOT met'})")
    for obj, said in failed:
        print(f"  failed: {obj}: {said}")


if __name__ == "__main__":
    main()
