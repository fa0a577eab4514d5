"""Ctrl-C and a killed batch: no traceback, no temporary files, exit 130, and no worker left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest


def _library(path, n=3000):
    path.write_text("".join(f"newmtl m{i}\nKd {i % 7 / 7:.2f} 0.5 0.3\nNs {i % 300}\n" for i in range(n)))
    return path


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _wait_for_workers(proc, n=1, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        kids = [k for k in _children(proc.pid) if os.path.exists(f"/proc/{k}")]
        if len(kids) >= n:
            return kids
        time.sleep(0.1)
    pytest.fail("no worker process started")


pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def test_ctrl_c_during_a_thumbs_batch(tmp_path):
    lib = _library(tmp_path / "lib.mtl", 20000)  # (far more than 2 s of work: the signal comes mid-batch)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "mtlstudio", "thumbs", str(lib), "-o", str(out), "--size", "32",
                             "--jobs", "2"], stderr=subprocess.PIPE, text=True, start_new_session=True)
    _wait_for_workers(proc)
    time.sleep(1.0)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends: every process of the group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-2000:]
    left = [os.path.join(d, n) for d, _, names in os.walk(out) for n in names if n.startswith(".")]
    assert left == []


def test_convert_usdz_interrupted_leaves_no_temporary_folder(tmp_path):
    assets = []
    for k in range(200):  # (far more than 3 s of work: the signal comes mid-batch)
        p = tmp_path / f"a{k}.mtl"
        _library(p, 300)
        assets.append(str(p))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "mtlstudio", "convert", *assets, "-o", str(out), "--format",
                             "usdz", "--jobs", "2"], stderr=subprocess.PIPE, text=True, start_new_session=True)
    _wait_for_workers(proc, 2)
    time.sleep(2.0)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err, err[-2000:]
    time.sleep(0.5)
    assert [n for n in os.listdir(out) if n.startswith(("tmp", "."))] == []  # (staging folders and temporary files)


def test_workers_die_with_a_killed_batch(tmp_path):
    lib = _library(tmp_path / "lib.mtl", 20000)
    proc = subprocess.Popen([sys.executable, "-m", "mtlstudio", "thumbs", str(lib), "-o", str(tmp_path / "out"),
                             "--size", "32", "--jobs", "2"], stderr=subprocess.DEVNULL, start_new_session=True)
    workers = [k for k in _wait_for_workers(proc) if k != proc.pid]
    time.sleep(1.0)
    proc.kill()
    proc.wait()
    end = time.monotonic() + 10
    while time.monotonic() < end and any(os.path.exists(f"/proc/{w}") and _alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if os.path.exists(f"/proc/{w}") and _alive(w)]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_workers_ignore_ctrl_c_from_their_first_instruction():
    """Hardening (from the last review): Ctrl-C while workers still start printed a worker's
    KeyboardInterrupt traceback; a worker started inside deaf_to_ctrl_c ignores SIGINT before any
    of its code runs, and the parent's handler is back after."""
    import multiprocessing as mp
    import signal

    from _signal_probe import report
    from mtlstudio.batch.inputs import deaf_to_ctrl_c

    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    before = signal.getsignal(signal.SIGINT)
    with deaf_to_ctrl_c():
        p = ctx.Process(target=report, args=(q,))
        p.start()
    assert signal.getsignal(signal.SIGINT) is before
    assert q.get(timeout=60) is True
    p.join(10)
    plain = ctx.Process(target=report, args=(q,))
    plain.start()
    assert q.get(timeout=60) is False  # (the check sees a difference: without it, Python's own handler)
    plain.join(10)
