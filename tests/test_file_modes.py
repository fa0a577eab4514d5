"""Files mtlstudio writes get the mode the user's umask gives (0644 under umask 022), not the 0600
of a temporary file; an edited file keeps its own mode."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys

import pytest

from helpers import SAMPLES


@pytest.fixture
def work(tmp_path):
    shutil.copytree(SAMPLES, tmp_path / "samples", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    return tmp_path


def _run(cwd, *args, umask=0o022):
    code = f"import os, sys; os.umask({umask}); from mtlstudio.cli import main; sys.exit(main({list(args)!r}))"
    r = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


def _modes(folder) -> dict:
    return {os.path.relpath(os.path.join(d, n), folder): stat.S_IMODE(os.stat(os.path.join(d, n)).st_mode)
            for d, _, names in os.walk(folder) for n in names}


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_follow_the_umask(work, umask, mode):
    (work / "out").mkdir()
    _run(work, "render", "samples/studio.mtl", "-m", "checker_wood", "--size", "16", "-o", "out/x.png", umask=umask)
    _run(work, "thumbs", "samples", "-o", "out/thumbs", "--size", "16", "--sheet", "--jobs", "1", umask=umask)
    _run(work, "convert", "samples/studio.mtl", "samples/studio_scene.obj", "-o", "out/usd", "--jobs", "1",
         umask=umask)
    _run(work, "convert", "samples/studio_scene.obj", "-o", "out/usdz", "--format", "usdz", "--jobs", "1", umask=umask)
    _run(work, "convert", "out/usd/studio.usda", "-o", "out/back", "--jobs", "1", umask=umask)
    _run(work, "set", "samples/studio.mtl", "glossy_plastic", "Ns", "10", "-o", "out/set.mtl", umask=umask)
    modes = _modes(work / "out")
    assert any(p.endswith("_normal.png") for p in modes)  # a baked texture is among them
    assert {p: m for p, m in modes.items() if m != mode} == {}


def test_render_into_a_missing_folder_names_the_users_file(work):
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "render", "samples/studio.mtl", "--size", "8", "-o",
                        "nodir/x.png"], cwd=work, capture_output=True, text=True)
    assert r.returncode == 1 and "nodir/x.png" in r.stderr and ".x.png." not in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_set_keeps_the_mode_of_the_file_it_edits(work):
    lib = work / "samples" / "studio.mtl"
    os.chmod(lib, 0o640)
    _run(work, "set", "samples/studio.mtl", "glossy_plastic", "Ns", "10")
    assert stat.S_IMODE(os.stat(lib).st_mode) == 0o640
