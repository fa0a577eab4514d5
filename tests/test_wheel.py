"""What users install: a wheel built from the checkout, installed away from it, runs render, thumbs
and convert on the samples it carries (the GLSL and the samples are package data)."""

from __future__ import annotations

import glob
import os
import subprocess
import sys
import sysconfig

import pytest

from helpers import ROOT


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """``(python command, environment)`` that imports mtlstudio from the installed wheel only."""
    base = tmp_path_factory.mktemp("wheel")
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                            "-w", str(base / "dist"), ROOT], capture_output=True, text=True)
    if build.returncode != 0:
        pytest.fail(f"the wheel did not build:\n{build.stdout[-2000:]}{build.stderr[-2000:]}")
    wheel = glob.glob(str(base / "dist" / "mtlstudio-*.whl"))
    assert len(wheel) == 1, wheel
    target = base / "site"
    inst = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                           wheel[0]], capture_output=True, text=True)
    assert inst.returncode == 0, inst.stderr[-2000:]
    # -S: no site-packages processing, so the checkout's editable install is not seen; the
    # dependencies come from this environment's site-packages, after the wheel's folder
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(target), sysconfig.get_paths()["purelib"],
                                                        sysconfig.get_paths()["platlib"]]))
    return [sys.executable, "-S"], env, base


def run(installed, *args, cwd):
    python, env, _ = installed
    return subprocess.run(python + list(args), capture_output=True, text=True, env=env, cwd=cwd, timeout=300)


def test_the_wheel_carries_its_data_and_is_the_one_imported(installed, tmp_path):
    code = ("import mtlstudio, os; from mtlstudio.resources import sample_path, shader_text; "
            "print(os.path.dirname(mtlstudio.__file__)); print(os.path.isfile(sample_path('studio.mtl'))); "
            "print('void main' in shader_text('preview.frag'))")
    r = run(installed, "-c", code, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    where, has_sample, has_shader = r.stdout.split()
    assert where.startswith(str(installed[2])) and has_sample == "True" and has_shader == "True"


def test_render_thumbs_convert_from_the_wheel(installed, tmp_path):
    r = run(installed, "-c", "from mtlstudio.resources import sample_path; print(sample_path())", cwd=tmp_path)
    samples = r.stdout.strip()
    lib, scene = os.path.join(samples, "studio.mtl"), os.path.join(samples, "studio_scene.obj")
    r = run(installed, "-m", "mtlstudio", "render", lib, "-m", "checker_wood", "--size", "64", "-o", "x.png",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "x.png").stat().st_size > 0
    r = run(installed, "-m", "mtlstudio", "thumbs", samples, "-o", "thumbs", "--size", "32", "--jobs", "1",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "thumbs" / "studio" / "glossy_plastic.png").is_file()
    assert (tmp_path / "thumbs" / "studio_scene.png").is_file()
    r = run(installed, "-m", "mtlstudio", "convert", scene, "-o", "usd", "--jobs", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "usd" / "studio_scene.usda").is_file()
