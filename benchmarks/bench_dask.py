"""Batches on a Dask cluster: 1,000 generated assets (an OBJ and its MTL each) converted to usdc on
a local cluster of 1 and of 2 worker processes, alternating (1, 2, 1, 2 ...) with the same best-of-N
for both, and the speed-up printed.  The cluster is started before the clock starts (a studio's
cluster is already running); each run includes connecting, the shared-file-system check and every
result streaming back.

Goal (issue "batches at studio scale"): 2 workers at least 1.6x faster than 1 (on a machine with 2
free cores; the client, the scheduler and the workers share them here).

Run: ``python benchmarks/bench_dask.py [--assets 1000] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.batch import convert  # noqa: E402
from mtlstudio.options import ConvertOptions  # noqa: E402


def assets(n: int, folder: str) -> list[str]:
    """n small assets: a cube OBJ with its own three-material library."""
    paths = []
    for k in range(n):
        base = os.path.join(folder, f"asset{k:05d}")
        with open(base + ".mtl", "w") as f:
            for i in range(3):
                f.write(f"newmtl m{i}\nKd {i / 3:.3f} 0.5 {k % 10 / 10:.2f}\nKs 0.3 0.3 0.3\nNs {20 + k % 200}\n")
        with open(base + ".obj", "w") as f:
            f.write(f"mtllib asset{k:05d}.mtl\n")
            f.write("".join(f"v {x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1)))
            for i, face in enumerate(((1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5),
                                      (2, 6, 8, 4))):
                f.write(f"usemtl m{i % 3}\nf {' '.join(map(str, face))}\n")
        paths.append(base + ".obj")
    return paths


def run_once(inputs: list[str], address: str, out: str) -> float:
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    tasks, errors, _ = convert.plan(inputs, out, ConvertOptions(format="usdc"))
    assert not errors, errors[:3]
    t = time.perf_counter()
    results = convert.run(tasks, 1, scheduler=address)
    dt = time.perf_counter() - t
    bad = [r for r in results if not r.ok]
    assert not bad, bad[0].messages
    return dt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--assets", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3, help="best of N for each cluster size (default 3)")
    args = ap.parse_args()
    try:
        from distributed import LocalCluster
    except ImportError:
        print('bench_dask: error: needs dask: pip install "mtlstudio[distributed]"', file=sys.stderr)
        return 2
    best = {1: float("inf"), 2: float("inf")}
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "in"))
        inputs = assets(args.assets, os.path.join(tmp, "in"))
        clusters = {n: LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                    silence_logs=logging.ERROR) for n in (1, 2)}
        try:
            for r in range(args.repeat):
                for n in (1, 2):  # ABAB
                    dt = run_once(inputs, clusters[n].scheduler_address, os.path.join(tmp, f"out{n}"))
                    best[n] = min(best[n], dt)
                    print(f"run {r + 1}: {n} worker(s): {dt:6.2f} s ({args.assets / dt:6.1f} assets/s)")
        finally:
            for c in clusters.values():
                c.close()
    print(f"{args.assets} assets, best of {args.repeat}: 1 worker {best[1]:.2f} s, 2 workers {best[2]:.2f} s, "
          f"speed-up {best[1] / best[2]:.2f}x (cores here: {os.cpu_count()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
