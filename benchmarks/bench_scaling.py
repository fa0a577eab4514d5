"""Batches grow linearly: thumbnails of a 10,000- and a 40,000-material library, and USD -> MTL of
1,000 to 8,000 materials, with the time per material printed for each size.

Goal (issue "hostile input"): linear, i.e. the time per material at the largest size is within
1.5x of the smallest (it was 12 s for 5k and 393 s for 40k thumbnails: quadratic).

Run: ``python benchmarks/bench_scaling.py [--thumbs 10000 40000] [--usd 1000 2000 4000 8000]``
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.batch import thumbs  # noqa: E402
from mtlstudio.options import ThumbnailOptions  # noqa: E402
from mtlstudio.mtl.document import parse  # noqa: E402
from mtlstudio.usd.export import convert_document  # noqa: E402
from mtlstudio.usd.importer import usd_to_mtl  # noqa: E402


def library(n: int, path: str) -> str:
    with open(path, "w", encoding="utf-8") as f:
        for i in range(n):
            f.write(f"newmtl m{i:06d}\nKd {(i % 7) / 7:.3f} 0.5 0.3\nKs 0.4 0.4 0.4\nNs {10 + i % 400}\nillum 2\n")
    return path


def time_thumbs(n: int, tmp: str) -> float:
    lib = library(n, os.path.join(tmp, f"lib{n}.mtl"))
    t = time.perf_counter()
    code = thumbs.run_batch([lib], os.path.join(tmp, f"thumbs{n}"), ThumbnailOptions(size=16), 1,
                            progress_stream=io.StringIO()).status
    assert code == 0
    return time.perf_counter() - t


def time_usd_to_mtl(n: int, tmp: str) -> float:
    lib = library(n, os.path.join(tmp, f"u{n}.mtl"))
    usd = os.path.join(tmp, f"u{n}.usdc")
    convert_document(parse(open(lib, "rb").read()), lib, usd)
    t = time.perf_counter()
    usd_to_mtl(usd, os.path.join(tmp, f"back{n}.mtl"))
    return time.perf_counter() - t


def report(what: str, sizes: list[int], fn) -> None:
    per = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            dt = fn(n, tmp)
            per[n] = dt / n
            print(f"{what}: {n:6d} materials: {dt:7.2f} s, {per[n] * 1e3:.3f} ms per material")
    growth = per[sizes[-1]] / per[sizes[0]]
    print(f"{what}: time per material at {sizes[-1]} / at {sizes[0]}: {growth:.2f}x "
          f"(goal <= 1.5x, linear: {'met' if growth <= 1.5 else 'NOT met'})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--thumbs", type=int, nargs="+", default=[10_000, 40_000])
    ap.add_argument("--usd", type=int, nargs="+", default=[1_000, 2_000, 4_000, 8_000])
    args = ap.parse_args()
    report("USD -> MTL", args.usd, time_usd_to_mtl)
    report("thumbnails at 16 px, one process", args.thumbs, time_thumbs)


if __name__ == "__main__":
    main()
