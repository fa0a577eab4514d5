"""Batches on a Dask cluster (``--scheduler``): a real scheduler with two worker processes."""

from __future__ import annotations

import filecmp
import os
import signal
import sys

import pytest

distributed = pytest.importorskip("distributed", reason="dask distributed is not installed (the [distributed] extra)")

from mtlstudio.batch import cluster  # noqa: E402
from mtlstudio.batch import convert  # noqa: E402
from mtlstudio.cli import main  # noqa: E402
from mtlstudio.resources import sample_path  # noqa: E402


@pytest.fixture(scope="module")
def scheduler():
    """A scheduler and two worker processes (with nannies, which restart a killed worker)."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as lc:
        yield lc.scheduler_address


def _libraries(folder, n: int, materials: int = 60) -> list[str]:
    os.makedirs(folder, exist_ok=True)
    paths = []
    for k in range(n):
        path = os.path.join(folder, f"lib{k:03d}.mtl")
        with open(path, "w") as f:
            for i in range(materials):
                f.write(f"newmtl m{i}\nKd {i / materials:.4f} 0.5 {k / max(n, 1):.4f}\nKs 0.2 0.2 0.2\n"
                        f"Ns {10 + i}\nd 0.{i % 9 + 1}\n")
        paths.append(path)
    return paths


def _same_tree(a, b):
    cmp = filecmp.dircmp(a, b)
    assert not cmp.left_only and not cmp.right_only, (cmp.left_only, cmp.right_only)
    _, mismatch, errors = filecmp.cmpfiles(a, b, cmp.common_files, shallow=False)
    assert not mismatch and not errors, mismatch + errors
    for sub in cmp.common_dirs:
        _same_tree(os.path.join(a, sub), os.path.join(b, sub))


def test_convert_on_the_cluster_writes_the_same_bytes(tmp_path, scheduler, capsys):
    samples = sample_path()
    inputs = [os.path.join(samples, "studio.mtl"), os.path.join(samples, "studio_scene.obj"),
              *_libraries(str(tmp_path / "in"), 6)]
    for fmt in ("usda", "usdz"):
        assert main(["convert", *inputs, "-o", str(tmp_path / f"local-{fmt}"), "--format", fmt, "--jobs", "1"]) == 0
        assert main(["convert", *inputs, "-o", str(tmp_path / f"dask-{fmt}"), "--format", fmt,
                     "--scheduler", scheduler]) == 0
        _same_tree(tmp_path / f"local-{fmt}", tmp_path / f"dask-{fmt}")  # (a usdz too: its members' times are fixed)
    assert "8 file(s) written" in capsys.readouterr().out


def test_thumbs_on_the_cluster_write_the_same_bytes(tmp_path, scheduler):
    samples = sample_path()
    args = [samples, "--size", "32", "--sheet"]
    assert main(["thumbs", *args, "-o", str(tmp_path / "local"), "--jobs", "1"]) == 0
    assert main(["thumbs", *args, "-o", str(tmp_path / "dask"), "--scheduler", scheduler]) == 0
    _same_tree(tmp_path / "local", tmp_path / "dask")


def test_a_bad_file_fails_only_its_own_task(tmp_path, scheduler, capsys):
    good = _libraries(str(tmp_path / "in"), 3)
    bad = tmp_path / "in" / "broken.obj"
    bad.write_bytes(b"v 0 0 0\nf 1 2 3\n")  # a face on vertices that do not exist
    assert main(["convert", *good, str(bad), "-o", str(tmp_path / "out"), "--scheduler", scheduler]) == 1
    err = capsys.readouterr()
    assert "broken.obj:2:3: error:" in err.err and "3 file(s) written" in err.out and "1 input(s) failed" in err.out
    assert sorted(os.listdir(tmp_path / "out")) == ["lib000.usda", "lib001.usda", "lib002.usda"]


def test_a_worker_killed_with_work_in_hand_costs_nothing(tmp_path, scheduler):
    inputs = _libraries(str(tmp_path / "in"), 24, materials=200)
    local, _, _ = convert.plan(inputs, str(tmp_path / "local"))
    os.makedirs(tmp_path / "local")
    assert all(r.ok for r in convert.run(local, 1))
    with distributed.Client(scheduler) as client:
        pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]

    class KillOnce:
        killed = False

        def step(self, _name):
            if not self.killed:  # the first result is in: the others are being worked on
                self.killed = True
                os.kill(victim, signal.SIGKILL)

    tasks, _, _ = convert.plan(inputs, str(tmp_path / "dask"))
    os.makedirs(tmp_path / "dask")
    progress = KillOnce()
    results = convert.run(tasks, 1, progress, scheduler=scheduler)
    assert progress.killed and all(r.ok for r in results), [r.messages for r in results if not r.ok]
    _same_tree(tmp_path / "local", tmp_path / "dask")  # every output whole, nothing half-written left


def test_a_worker_that_cannot_see_the_inputs_is_named(tmp_path, scheduler):
    with distributed.Client(scheduler) as client:
        with pytest.raises(cluster.ClusterError, match="does not see .*nowhere.mtl.*shares"):
            cluster.check_shared(client, [str(tmp_path / "nowhere.mtl")], str(tmp_path))
        with pytest.raises(cluster.ClusterError, match="cannot write"):
            cluster.check_shared(client, [], str(tmp_path / "no-such-folder"))


def test_scheduler_from_the_environment_and_local_n(monkeypatch):
    monkeypatch.setenv("MTLSTUDIO_SCHEDULER", "tcp://10.0.0.1:8786")
    assert cluster.scheduler_address(None) == "tcp://10.0.0.1:8786"
    assert cluster.scheduler_address("local:2") == "local:2"
    monkeypatch.setenv("MTLSTUDIO_SCHEDULER", "")
    assert cluster.scheduler_address(None) is None
    with pytest.raises(cluster.ClusterError, match="local:N needs"):
        with cluster.connect("local:0"):
            pass


def test_without_dask_the_option_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    lib = _libraries(str(tmp_path / "in"), 1)
    assert main(["convert", *lib, "-o", str(tmp_path / "out"), "--scheduler", "local:1"]) == 1
    assert 'pip install "mtlstudio[distributed]"' in capsys.readouterr().err


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MTLSTUDIO_SCHEDULER_TIMEOUT", "1")
    lib = _libraries(str(tmp_path / "in"), 1)
    assert main(["thumbs", *lib, "-o", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:9"]) == 1
    assert "cannot reach the scheduler" in capsys.readouterr().err


def test_the_api_takes_a_scheduler(tmp_path, scheduler):
    import mtlstudio

    lib = _libraries(str(tmp_path / "in"), 2)
    written = mtlstudio.to_usd(lib, tmp_path / "out", scheduler=scheduler)
    assert sorted(os.path.basename(p) for p in written) == ["lib000.usda", "lib001.usda"]
    pngs = mtlstudio.thumbnails(lib[:1], tmp_path / "th", size=16, scheduler=scheduler)
    assert len(pngs) == 60


@pytest.mark.parametrize("value, want", [("inf", "3600.0s"), ("1e308", "3600.0s"), ("nan", "20.0s"), ("abc", "20.0s"),
                                         ("-5", "0.1s"), ("7.5", "7.5s")])
def test_the_scheduler_timeout_is_always_a_finite_wait(monkeypatch, value, want):
    """(hardening, D4: inf was a KeyError inside dask, 1e308 a wait for ever)"""
    from mtlstudio.batch import cluster

    monkeypatch.setenv("MTLSTUDIO_SCHEDULER_TIMEOUT", value)
    assert cluster._connect_timeout() == want  # (the one function that reads it)


def test_local_n_is_capped_by_cores_and_inputs():
    """Hardening D5: local:1000 for three inputs starts three workers, never more than the cores."""
    from mtlstudio.batch.cluster import ClusterError, local_workers

    assert local_workers("local:1000", items=3, cores=16) == 3
    assert local_workers("local:1000", items=500, cores=2) == 2
    assert local_workers("local:2", items=500, cores=16) == 2
    assert local_workers("tcp://h:8786", items=3) is None
    with pytest.raises(ClusterError):
        local_workers("local:0")


def test_a_silent_port_is_no_wait_for_ever(tmp_path, monkeypatch, capsys):
    """Hardening D1: a --scheduler that accepts and never answers (an HTTP server, a silent port)
    hung for good; it is now a clear error within MTLSTUDIO_SCHEDULER_TIMEOUT (and a few seconds)."""
    import socket
    import threading
    import time

    pytest.importorskip("distributed")
    from mtlstudio.cli import main

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(5)
    held = []
    threading.Thread(target=lambda: [held.append(srv.accept()) for _ in range(5)], daemon=True).start()
    (tmp_path / "a.mtl").write_text("newmtl a\nKd 1 0 0\n")
    monkeypatch.setenv("MTLSTUDIO_SCHEDULER_TIMEOUT", "1")
    t = time.perf_counter()
    code = main(["convert", str(tmp_path / "a.mtl"), "-o", str(tmp_path / "out"), "--scheduler",
                 f"tcp://127.0.0.1:{srv.getsockname()[1]}"])
    err = capsys.readouterr().err
    assert code == 1 and "cannot reach the scheduler" in err and time.perf_counter() - t < 30, err
    srv.close()


@pytest.mark.parametrize("answer", [b"SSH-2.0-OpenSSH_8.9p1 Ubuntu-3\r\n", b"\xff" * 64, b"HTTP/1.1 400 Bad Request\r\n\r\n"])
def test_a_scheduler_address_that_answers_something_else(tmp_path, monkeypatch, capsys, answer):
    """Hardening D2: an SSH banner (read as a frame length: 'Unable to allocate 2.82 EiB'), garbage or
    an HTTP answer is one line, exit 1; so is a scheme dask's client is not set up for."""
    import socket
    import threading

    pytest.importorskip("distributed")
    from mtlstudio.cli import main

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(5)

    def serve():
        for _ in range(5):
            try:
                c, _ = srv.accept()
                c.sendall(answer)
            except OSError:
                return

    threading.Thread(target=serve, daemon=True).start()
    (tmp_path / "a.mtl").write_text("newmtl a\nKd 1 0 0\n")
    monkeypatch.setenv("MTLSTUDIO_SCHEDULER_TIMEOUT", "1")
    code = main(["convert", str(tmp_path / "a.mtl"), "-o", str(tmp_path / "out"), "--scheduler",
                 f"tcp://127.0.0.1:{srv.getsockname()[1]}"])
    err = capsys.readouterr().err
    assert code == 1 and "cannot reach the scheduler" in err and len(err.splitlines()) == 1, err
    assert "out of memory" not in err and "Traceback" not in err
    srv.close()
    for scheme in ("tls", "ws", "ucx"):
        assert main(["convert", str(tmp_path / "a.mtl"), "-o", str(tmp_path / "out"), "--scheduler",
                     f"{scheme}://127.0.0.1:1"]) == 1
        assert "addresses are not supported" in capsys.readouterr().err
