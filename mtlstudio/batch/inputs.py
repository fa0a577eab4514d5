"""Batch inputs: files, folders and globs expanded, and the progress bar of a batch."""

from __future__ import annotations

import glob
import os
import sys


def expand_inputs(inputs: list[str]) -> tuple[list[str], list[str]]:
    """Files from files, folders (recursively: *.mtl, *.obj) and globs; and inputs that matched nothing."""
    files, missing = [], []
    for item in inputs:
        if os.path.isdir(item):
            found = sorted(p for p in glob.glob(os.path.join(item, "**", "*"), recursive=True)
                           if p.lower().endswith((".mtl", ".obj")) and os.path.isfile(p))
        elif any(c in item for c in "*?["):
            found = sorted(p for p in glob.glob(item, recursive=True) if os.path.isfile(p))
        else:
            found = [item] if os.path.exists(item) else []
        if not found:
            missing.append(item)
        files += found
    seen = set()
    return [f for f in files if not (f in seen or seen.add(f))], missing


# -- the batch -----------------------------------------------------------------------------
class Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total: int, stream=None):
        self.total = max(total, 1)
        self.done = 0
        self.stream = stream or sys.stderr
        self.on = self.stream.isatty()

    def step(self, what: str = ""):
        self.done += 1
        if self.on:
            w = 30
            k = int(w * self.done / self.total)
            self.stream.write(f"\r[{'#' * k}{'.' * (w - k)}] {self.done}/{self.total} {what[:40]:40s}")
            self.stream.flush()

    def close(self):
        if self.on:
            self.stream.write("\n")
