"""Does the exported USD look like the Blinn-Phong preview the artist tuned? (issue 22)

For every material of ``samples/`` and the shared corpus, except PBR-extension ones (Pr / Pm / Pc /
Ps present: they are not tuned in Blinn-Phong) and those with Ns < 1 and Ks > 0 (a flat white look
no GGX lobe has), a 96 x 96 thumbnail in both models under the studio rig, ``--env none`` (the
same direct light for both), and the mean CIE76 difference over the pixels both cover
(``preview/appearance.py``).  Goal: median <= 3, 95th percentile <= 10.  The same under
``--env studio`` is printed beside it, and under ``--specular literal`` (the old mapping) for
comparison; then the worst materials with what differs.

    python benchmarks/bench_appearance.py [--corpus ../shared/corpus]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.preview.appearance import percentile  # noqa: E402
from mtlstudio.usd.appearance import SIZE, materials, measure  # noqa: E402


def summary(rows) -> tuple[float, float, float]:
    v = [r[0] for r in rows if r[0] == r[0]]  # (nan: two pictures with no pixel in common, d 0)
    return percentile(v, 50), percentile(v, 95), sum(v) / max(len(v), 1)


def main():
    from mtlstudio.preview.environment import studio

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(ROOT), "shared", "corpus"))
    args = ap.parse_args()
    if not os.path.isdir(args.corpus):
        sys.exit(f"no corpus at {args.corpus}: give --corpus (the shared corpus is ../shared/corpus)")
    mats, left = materials([os.path.join(ROOT, "samples"), args.corpus])
    print(f"{len(mats)} materials (left out: {left['PBR']} PBR, {left['Ns < 1 with Ks']} with Ns < 1 and Ks > 0), "
          f"{SIZE} x {SIZE}, the studio rig")
    t = time.perf_counter()
    none = measure(mats, None)
    env = measure(mats, studio())
    literal = measure(mats, None, "literal")
    ambient = measure(mats, None, ambient=(0.1, 0.1, 0.1))
    print(f"(measured in {time.perf_counter() - t:.1f} s)")
    for label, rows in (("--env none (the goal)", none), ("--env studio", env), ("--env none, --specular literal",
                                                                                   literal),
                        ("--env none, --ambient 0.1,0.1,0.1", ambient)):
        med, p95, mean = summary(rows)
        goal = f" (goal median <= 3, 95th <= 10: {'met' if med <= 3 and p95 <= 10 else 'NOT met'})" \
            if label.endswith("(the goal)") else ""
        print(f"{label:32s} mean dE {mean:5.2f}  median {med:5.2f}  95th percentile {p95:5.2f}{goal}")
    print("worst under --env none:")
    for de, path, name, why in sorted(none, key=lambda r: -r[0])[:8]:
        where = os.path.relpath(path, os.path.dirname(ROOT))
        print(f"  {de:6.2f}  {where} '{name}': {'; '.join(why) or 'the lobes differ in shape'}")


if __name__ == "__main__":
    main()
