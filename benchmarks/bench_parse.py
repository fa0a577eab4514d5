"""Parse and validate a generated 100,000-material library (about 8 MB).

Goal (issue 2): under 2 s on a 2-core machine; ``mtlstudio dump`` of the file at most 1.5x what
``mtlstudio check`` of it costs (issue 14).  Prints MB/s, and the ratio
against trimesh's MTL reader on the same bytes, measured in the same run
(a reader that keeps far less: no comments, no order, no options).

Run: ``python benchmarks/bench_parse.py [--materials N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import gc
import os
import subprocess
import tempfile
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from mtlstudio import parse  # noqa: E402
from mtlstudio.mtl.check import check_document  # noqa: E402


def generate(n: int, seed: int = 1) -> bytes:
    rnd = random.Random(seed)
    out = ["# generated benchmark library\n"]
    for i in range(n):
        r, g, b = (rnd.random() for _ in range(3))
        out.append(f"\nnewmtl mat_{i:06d}\n"
                   f"Kd {r:.3f} {g:.3f} {b:.3f}\n"
                   f"Ks 0.5 0.5 0.5\n"
                   f"Ns {rnd.uniform(1, 500):.1f}\n"
                   f"illum 2\n")
        if i % 4 == 0:
            out.append(f"map_Kd -s 2 2 tex/d{i % 100:02d}.png\n")
    return "".join(out).encode()


def best_of(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        gc.collect()  # the previous run's garbage is not this run's cost
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--materials", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    data = generate(args.materials)
    mb = len(data) / 1e6

    def ours():
        doc = parse(data)
        diags = check_document(doc)
        assert len(doc.materials) == args.materials and not diags

    t_ours = best_of(ours, args.repeat)
    print(f"mtlstudio parse+validate: {args.materials} materials, {mb:.2f} MB: {t_ours:.3f} s, {mb / t_ours:.1f} MB/s "
          f"(goal < 2 s: {'met' if t_ours < 2.0 else 'NOT met'})")
    # the whole command, Python start-up and texture look-ups included
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "big.mtl")
        with open(path, "wb") as f:
            f.write(data)
        cmd = [sys.executable, "-m", "mtlstudio", "check", path]
        dump = [sys.executable, "-m", "mtlstudio", "dump", path]
        t_cli, t_dump = float("inf"), float("inf")
        for _ in range(args.repeat):  # alternating, the best of each
            t_cli = min(t_cli, best_of(lambda: subprocess.run(cmd, stdout=subprocess.DEVNULL, check=False), 1))
            t_dump = min(t_dump, best_of(lambda: subprocess.run(dump, stdout=subprocess.DEVNULL, check=False), 1))
    print(f"`mtlstudio check` on the file, whole process: {t_cli:.3f} s")
    print(f"`mtlstudio dump` on the file, whole process: {t_dump:.3f} s, {t_dump / t_cli:.2f}x check "
          f"(goal <= 1.5x: {'met' if t_dump <= 1.5 * t_cli else 'NOT met'})")
    try:
        from trimesh.exchange.obj import parse_mtl
    except ImportError:
        print("trimesh not installed: no baseline")
        return
    t_tri = best_of(lambda: parse_mtl(data), args.repeat)
    print(f"trimesh parse_mtl (baseline, same bytes, keeps no comments/order/options): {t_tri:.3f} s, "
          f"{mb / t_tri:.1f} MB/s")
    print(f"ratio mtlstudio / trimesh time: {t_ours / t_tri:.2f}x")


if __name__ == "__main__":
    main()
