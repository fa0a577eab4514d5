"""``mtlstudio bench accuracy``: the accuracy-versus-time report (see docs/accuracy.md)."""

from __future__ import annotations

import sys
import time


def add_parser(sub):
    b = sub.add_parser("bench", help="measured reports: `bench accuracy`")
    bs = b.add_subparsers(dest="bench", metavar="REPORT", required=True)
    a = bs.add_parser("accuracy", help="what each preview setting costs in time and buys in accuracy",
                      description="Measure shading, tessellation, MSAA, precision, specular model and texture "
                                  "filtering against an analytic supersampled ground truth, and the environment "
                                  "light's prefilter samples, roughness levels, map size, irradiance map size and "
                                  "DFG table size against a Monte-Carlo ground truth; write DIR/accuracy.csv, "
                                  "DIR/accuracy.md and plots.")
    a.add_argument("--out", required=True, metavar="DIR")
    a.add_argument("--quick", action="store_true", help="fewer frames and a smaller default size (under 2 minutes)")
    a.add_argument("--size", type=int, default=None, help="image size (default 256, 128 with --quick)")
    a.add_argument("--samples", type=int, default=8, help="ground-truth samples per pixel per axis (default 8)")
    return b


def run(args) -> int:
    from mtlstudio.preview.accuracy import write_report

    size = args.size or (128 if args.quick else 256)
    if not 16 <= size <= 2048:
        print(f"mtlstudio bench: error: --size must be 16..2048, got {size}", file=sys.stderr)
        return 2
    if args.samples < 8:
        print("mtlstudio bench: error: --samples must be 8 or more (the ground truth is at least 8 x 8 "
              "supersampled)", file=sys.stderr)
        return 2
    t = time.perf_counter()
    try:
        write_report(args.out, size, quick=args.quick, ss=args.samples, log=lambda m: print(m, file=sys.stderr))
    except RuntimeError as e:
        print(f"mtlstudio bench: error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}/accuracy.csv, accuracy.md, error_vs_time.png, error_crops.png "
          f"({time.perf_counter() - t:.0f} s)")
    return 0
