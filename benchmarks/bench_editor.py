"""Editor frame time: the whole GUI with the live preview at 1280 x 800, under Xvfb on llvmpipe.

Goal (issue 6): 30 fps or more with the sample library (issue 22: with the studio environment
on, as the editor has it by default; brushed_metal reflects it, and the split view's
UsdPreviewSurface half is lit by it).  Runs the real window for --frames frames
(the first 10 are warm-up) and prints the median frame time and fps, once with the sample
library's first material and once with the split Blinn-Phong | Phong comparison.

Idle (issue "the editor, as an artist uses it"): the window left alone for --idle seconds, the CPU
time of the whole process (llvmpipe's threads included) over the wall time after the first four
seconds; goal < 5 % of a core.

Run: ``xvfb-run -a -s "-screen 0 1400x900x24 -noreset" python benchmarks/bench_editor.py [--frames 120] [--idle 10]``
(``-noreset``: this opens one window after another, and an Xvfb left without clients resets, so a
window opened just then finds no display.)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from mtlstudio.app import main as app  # noqa: E402
from mtlstudio.app import state  # noqa: E402


def measure(frames: int, split: bool, selected: int, editing: bool, library: str | None = None,
            compare_with: str = "phong", env: str = "studio") -> float:
    """Median frame time; with ``editing``, Kd changes every frame (a slider being dragged);
    ``library``: another file than the sample library.  The view has its default studio environment."""
    opened = state.AppState.open
    holder = {}

    def open_with(path):
        st = holder["st"] = opened(path)
        st.view.split, st.selected, st.view.compare_with, st.view.env = split, selected, compare_with, env
        return st

    app.AppState.open = open_with
    original_after = app.Editor.after_frame

    def after(self):
        if editing:
            k = self.frame % 50 / 50
            self.state.set_value("Kd", (k, 0.3, 1 - k), snapshot=False)
        original_after(self)

    app.Editor.after_frame = after
    try:
        ed = app.run(library or state.SAMPLE, frames=frames)
    finally:
        app.AppState.open = opened
        app.Editor.after_frame = original_after
    return statistics.median(ed.frame_times[10:])


def measure_idle(seconds: float) -> float:
    """The share of a core the editor uses with nothing happening (after four seconds: the window
    runs at full rate for three seconds after its last event, the opening)."""
    import time

    original_after = app.Editor.after_frame
    marks = {}

    def after(self):
        now = time.perf_counter(), time.process_time()
        marks.setdefault("start", now) if now[0] - marks.setdefault("open", now)[0] >= 4.0 else None
        marks["end"] = now
        original_after(self)

    app.Editor.after_frame = after
    try:
        app.run(state.SAMPLE, seconds=seconds)
    finally:
        app.Editor.after_frame = original_after
    (w0, c0), (w1, c1) = marks["start"], marks["end"]
    return (c1 - c0) / max(w1 - w0, 1e-9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--materials", type=int, default=5000, help="materials of the large library (default 5000)")
    ap.add_argument("--idle", type=float, default=14.0, help="seconds left alone for the idle measurement (0: skip it)")
    args = ap.parse_args()
    if args.idle > 0:
        share = measure_idle(args.idle)
        print(f"{'idle, ' + str(args.idle) + ' s':38s} {share * 100:6.1f} % of a core "
              f"(goal < 5 %: {'met' if share < 0.05 else 'NOT met'})")
    for label, split, sel, editing, other in (("glossy_plastic, idle", False, 1, False, "phong"),
                                              ("glossy_plastic, dragging Kd", False, 1, True, "phong"),
                                              ("checker_wood (texture), dragging Kd", False, 3, True, "phong"),
                                              ("split comparison, dragging Kd", True, 1, True, "phong"),
                                              ("brushed_metal (reflects), dragging Kd", False, 2, True, "phong"),
                                              ("split with USD + studio, dragging Kd", True, 10, True,
                                               "usdpreviewsurface")):
        t = measure(args.frames, split, sel, editing, compare_with=other)
        print(f"{label:38s} {t * 1e3:6.1f} ms per frame, {1 / t:5.1f} fps"
              f" (goal >= 30 fps: {'met' if 1 / t >= 30 else 'NOT met'})")
    # what the environment costs the editor: the same drags with it and without it, alternating
    for label, split, sel, other in (("brushed_metal", False, 2, "phong"),
                                     ("split with UsdPreviewSurface", True, 10, "usdpreviewsurface")):
        on, off = [], []
        for _ in range(2):
            on.append(measure(args.frames, split, sel, True, compare_with=other, env="studio"))
            off.append(measure(args.frames, split, sel, True, compare_with=other, env="none"))
        print(f"{label}, dragging Kd: studio {min(on) * 1e3:.1f} ms, none {min(off) * 1e3:.1f} ms per frame: "
              f"{min(on) / min(off):.2f}x")
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:  # a large library: the list shows only the rows in view
        big = os.path.join(tmp, "big.mtl")
        with open(big, "w") as f:
            f.write("".join(f"newmtl m{i:05d}\nKd 0.5 {i % 7 / 7:.3f} 0.5\nKs 0.5 0.5 0.5\nNs 10\nillum 2\n"
                            for i in range(args.materials)))
        t = measure(args.frames, False, 1, True, big)
        print(f"{f'{args.materials} materials, dragging Kd':38s} {t * 1e3:6.1f} ms per frame, {1 / t:5.1f} fps"
              f" (goal >= 30 fps: {'met' if 1 / t >= 30 else 'NOT met'})")


if __name__ == "__main__":
    main()
