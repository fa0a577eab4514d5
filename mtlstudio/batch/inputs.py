"""Batch inputs: files, folders and globs expanded, and the progress bar of a batch."""

from __future__ import annotations

import contextlib
import glob
import os
import sys

from mtlstudio.kinds import FOLDER_KINDS, suffix_kind


def expand_inputs(inputs: list[str], folder_kinds: tuple[str, ...] = FOLDER_KINDS) -> tuple[list[str], list[str]]:
    """Files from files, folders (recursively: the files whose suffix names one of ``folder_kinds``)
    and globs; and inputs that matched nothing."""
    files, missing = [], []
    for item in inputs:
        if os.path.isdir(item):
            found = walk_folder(item, folder_kinds)
        elif any(c in item for c in "*?["):
            found = sorted(p for p in glob.glob(item, recursive=True) if os.path.isfile(p))
        else:
            found = [item] if os.path.exists(item) else []
        if not found:
            missing.append(item)
        files += found
    seen = set()
    return [f for f in files if not (f in seen or seen.add(f))], missing


def walk_folder(root: str, kinds: tuple[str, ...]) -> list[str]:
    """The regular files under ``root`` whose suffix names one of ``kinds``, sorted: symlinked
    sub-folders are not followed (a loop of links cannot hang the walk, a link cannot lead out of
    the tree), a linked file is taken only where it lies inside the tree, and each real file once
    (two names of one file, a hard link or a link to a file of the tree, are one input)."""
    import stat

    root_real = os.path.realpath(root)
    found = []
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in filenames:
            path = os.path.join(dirpath, name)
            if suffix_kind(path) not in kinds:
                continue
            try:
                st = os.stat(path)
            except OSError:  # (a dangling link)
                continue
            real = os.path.realpath(path)
            if stat.S_ISREG(st.st_mode) and (real == root_real or real.startswith(root_real + os.sep)):
                found.append((os.path.islink(path), path, (st.st_dev, st.st_ino)))
    seen, out = set(), []
    for _, path, key in sorted(found):  # (a file's own name before the names of links to it)
        if key not in seen:
            seen.add(key)
            out.append(path)
    return sorted(out)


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


#: what a worker process costs before it does any work (spawn, imports, a GL context or usd-core;
#: docs/benchmarks.md, design measurements)
WORKER_START_S = 0.5


def default_jobs(files: list[str], *, seconds_per_item: float, seconds_per_mb: float, cores: int | None = None) -> int:
    """How many processes a batch should use when ``--jobs`` is not given: one, unless the work
    (estimated from the number of items and their size) is long enough that the workers pay for
    their start; never more than the cores or the items.  Never slower than one process by more
    than a worker's start, and usually faster (``benchmarks/bench_convert.py`` measures it)."""
    cores = cores or os.cpu_count() or 1
    total_mb = 0.0
    for f in files:
        try:
            total_mb += os.stat(f).st_size / 1e6
        except OSError:
            pass
    work = len(files) * seconds_per_item + total_mb * seconds_per_mb
    # k workers save about work * (1 - 1/k) and cost (k - 1) starts: worth it while a start is less
    # than a quarter of each worker's share
    k = int(work / (4 * WORKER_START_S))
    return max(1, min(cores, len(files), k))


@contextlib.contextmanager
def deaf_to_ctrl_c():
    """Start worker processes inside: they ignore Ctrl-C from their first instruction (an ignored
    signal stays ignored across spawn's exec, and Python then installs no KeyboardInterrupt
    handler), not only once ``become_worker`` runs, so a Ctrl-C while they start is no worker's
    traceback; this process's own handler is back when the block ends."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def become_worker() -> None:
    """What every worker process of a batch does first: leave Ctrl-C to the main process (which
    stops the batch and says so once, instead of a traceback per worker), turn a termination into
    a clean exit (temporary files removed by their ``finally``), and die with its parent even when
    the parent is killed with -9 (Linux ``PR_SET_PDEATHSIG``)."""
    import signal

    def terminated(*_):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # once: a second one (the parent's death) must not
        sys.exit(143)  # cut short the clean-up that this exit runs

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, terminated)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    # the parent died before the line above (a worker still starting when it was killed): its
    # orphans are re-parented, to init or to whatever subreaper a container runs, so compare with
    # the parent that started us rather than with pid 1
    import multiprocessing

    parent = multiprocessing.parent_process()
    if os.getppid() == 1 or (parent is not None and parent.pid is not None and os.getppid() != parent.pid):
        sys.exit(143)
