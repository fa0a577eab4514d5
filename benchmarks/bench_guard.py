"""What the usd-core guard (usd/guard.py: USD files read first in a guarded child process) costs:
whole ``mtlstudio render x.usdz`` processes and a ``thumbs`` batch of USD assets, with the guard
on and ``MTLSTUDIO_USD_GUARD=off``, alternating (ABAB), best of ``--repeat`` for both.

Run: ``python benchmarks/bench_guard.py [--repeat 5] [--corpus ../shared/corpus]``
"""

from __future__ import annotations

import argparse
import glob
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _timed(args, guard: bool) -> float:
    env = dict(os.environ, MTLSTUDIO_USD_GUARD="on" if guard else "off")
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "mtlstudio", *args], check=True, env=env, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(ROOT), "shared", "corpus"))
    args = ap.parse_args()
    objs = sorted(glob.glob(os.path.join(args.corpus, "**", "*.obj"), recursive=True))
    if not objs:
        sys.exit(f"no OBJ files under {args.corpus}: give --corpus (the shared corpus is ../shared/corpus)")
    with tempfile.TemporaryDirectory() as tmp:
        for obj in objs + [os.path.join(ROOT, "samples", "studio_scene.obj")]:
            subprocess.run([sys.executable, "-m", "mtlstudio", "convert", obj, "--format", "usdz", "-o", tmp,
                            "--force"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        usdz = sorted(glob.glob(os.path.join(tmp, "*.usdz")))
        one = os.path.join(tmp, "studio_scene.usdz")
        cases = {"render studio_scene.usdz --size 256": ["render", one, "--size", "256", "-o",
                                                          os.path.join(tmp, "r.png")],
                 f"thumbs of {len(usdz)} usdz assets, --jobs 1": ["thumbs", *usdz, "-o", os.path.join(tmp, "t"),
                                                                  "--size", "128", "--jobs", "1"]}
        for label, cmd in cases.items():
            best = {True: float("inf"), False: float("inf")}
            for _ in range(args.repeat):
                for guard in (True, False):
                    best[guard] = min(best[guard], _timed(cmd, guard))
            print(f"{label}, whole process, best of {args.repeat} (alternating): guard on {best[True]:.2f} s, "
                  f"off {best[False]:.2f} s: {best[True] / best[False]:.2f}x (+{best[True] - best[False]:.2f} s)")


if __name__ == "__main__":
    main()
