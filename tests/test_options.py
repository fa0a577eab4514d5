"""One options model (mtlstudio/options.py): the command line's flags and the API's keywords are the
same options, checked once, with the same messages (the flag on the command line, the keyword in
the API); and the API does what the command does, on the same inputs."""

from __future__ import annotations

import argparse
import inspect
import os
import shutil
import warnings

import numpy as np
import pytest

import mtlstudio
from helpers import SAMPLES
from mtlstudio.cli import build_parser, main
from mtlstudio.options import ConvertOptions, OptionError, RenderOptions, ThumbnailOptions

STUDIO = os.path.join(SAMPLES, "studio.mtl")
SCENE = os.path.join(SAMPLES, "studio_scene.obj")
API_ONLY = {"options", "errors"}  # what a script has that a command line does not


def _dests(command: str) -> set[str]:
    sub = next(a for a in build_parser(command)._actions if isinstance(a, argparse._SubParsersAction))
    return {a.dest for a in sub.choices[command]._actions if a.dest != "help"}


@pytest.mark.parametrize("command, function", [("render", mtlstudio.render), ("thumbs", mtlstudio.thumbnails),
                                               ("convert", mtlstudio.to_usd)])
def test_every_flag_is_a_keyword_and_every_keyword_a_flag(command, function):
    params = set(inspect.signature(function).parameters)
    assert _dests(command) == params - API_ONLY
    assert API_ONLY <= params or command == "render" and params - _dests(command) == {"options"}


@pytest.mark.parametrize("cls", [RenderOptions, ThumbnailOptions, ConvertOptions])
def test_the_defaults_of_the_api_are_the_defaults_of_the_options(cls):
    fn = {RenderOptions: mtlstudio.render, ThumbnailOptions: mtlstudio.thumbnails, ConvertOptions: mtlstudio.to_usd}
    params = inspect.signature(fn[cls]).parameters
    for f, _ in cls.opts():
        assert params[f.name].default == f.default, f.name


@pytest.mark.parametrize("kwargs, says", [
    ({"size": 0}, "size must be 1..16384, got 0"), ({"size": 8.5}, "size must be a whole number, got 8.5"),
    ({"size": True}, "size must be a whole number"), ({"fov": 0}, "fov must be between 0 and 180 degrees, got 0"),
    ({"msaa": 3}, "msaa must be one of 1, 2, 4, 8, got 3"), ({"camera": (float("nan"), 0, 3)}, "camera must be finite"),
    ({"ambient": (1, 1)}, "ambient: expected 3 numbers, got 2"), ({"lights": [None]}, "each light is a spec"),
    ({"shading": "bogus"}, "shading must be one of phong, gouraud, flat, got 'bogus'"),
    ({"lights": ["laser:1,2,3"]}, "the type must be directional, point or spot"),
    ({"camera": "1,x,3"}, "camera: expected numbers separated by commas"),
])
def test_bad_values_are_refused_once_by_name(kwargs, says):
    with pytest.raises(OptionError, match=says.replace("(", r"\(")):
        mtlstudio.render(STUDIO, **kwargs)
    assert issubclass(OptionError, mtlstudio.MtlstudioError)


@pytest.mark.parametrize("fn, kwargs, says", [
    (mtlstudio.to_usd, {"force": "no"}, "force must be True or False, got 'no'"),
    (mtlstudio.to_usd, {"scheduler": 3}, "scheduler must be text, got 3"),
    (mtlstudio.to_usd, {"format": "fbx"}, "format must be one of usda, usdc, usdz"),
    (mtlstudio.to_usd, {"jobs": 0}, "jobs must be 1 or more, got 0"),
    (mtlstudio.thumbnails, {"size": 8.5}, "size must be a whole number, got 8.5"),
    (mtlstudio.thumbnails, {"size": 4}, "size must be 8..8192, got 4"),
])
def test_batches_refuse_bad_values_before_any_work(tmp_path, fn, kwargs, says):
    with pytest.raises(OptionError, match=says):
        fn([STUDIO], tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_the_command_line_says_the_same_with_the_flag(tmp_path, capsys):
    assert main(["render", STUDIO, "-o", str(tmp_path / "x.png"), "--size", "0"]) == 1
    assert "mtlstudio render: error: --size must be 1..16384, got 0" in capsys.readouterr().err
    assert main(["thumbs", STUDIO, "-o", str(tmp_path / "t"), "--size", "4"]) == 2
    assert "mtlstudio thumbs: error: --size must be 8..8192, got 4" in capsys.readouterr().err
    assert main(["convert", STUDIO, "-o", str(tmp_path / "u"), "--jobs", "0"]) == 2
    assert "mtlstudio convert: error: --jobs must be 1 or more, got 0" in capsys.readouterr().err


def test_an_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="sizee"):
        mtlstudio.render(STUDIO, sizee=8)


def test_options_objects_and_keywords_combine():
    opts = RenderOptions(size=16, shading="flat")
    a = mtlstudio.render(STUDIO, "glossy_plastic", options=opts)
    b = mtlstudio.render(STUDIO, "glossy_plastic", size=16, shading="flat")
    c = mtlstudio.render(STUDIO, "glossy_plastic", options=RenderOptions(size=32), size=16, shading="flat")
    assert a.shape == (16, 16, 4) and np.array_equal(a, b) and np.array_equal(a, c)
    with pytest.raises(TypeError, match="RenderOptions"):
        mtlstudio.render(STUDIO, options=ThumbnailOptions())


# -- the API does what the command does ----------------------------------------------------------
@pytest.fixture
def work(tmp_path, monkeypatch):
    shutil.copytree(SAMPLES, tmp_path / "samples", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    monkeypatch.chdir(tmp_path)
    assert main(["convert", "samples/studio_scene.obj", "-o", "usd", "--format", "usdz"]) == 0
    assert main(["convert", "samples/studio.mtl", "-o", "usd"]) == 0
    return tmp_path


@pytest.mark.parametrize("path", ["samples/studio.mtl", "samples/studio_scene.obj", "usd/studio.usda",
                                  "usd/studio_scene.usdz", "samples/textures/checker_diffuse.png"])
def test_check_says_what_the_command_says(work, capsys, path):
    status = main(["check", path])
    printed = capsys.readouterr().out.splitlines()
    diags = mtlstudio.check(path)
    assert [d.format(d.path) for d in diags] == printed
    assert status == (1 if any(d.is_error for d in diags) else 0)


def test_check_of_an_obj_checks_it_and_its_libraries_not_as_an_mtl(work):
    obj = "samples/studio_scene.obj"
    diags = mtlstudio.check(obj)
    assert not [d for d in diags if d.code == "before-newmtl"]  # (it was read as an MTL: 55 of them)
    broken = work / "broken.obj"
    broken.write_text("mtllib samples/studio.mtl\nusemtl nope\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    got = [(d.path, d.line, d.code) for d in mtlstudio.check(broken) if d.code == "usemtl-unknown"]
    assert got == [(str(broken), 2, "usemtl-unknown")]


@pytest.mark.parametrize("path, material", [("samples/studio.mtl", "checker_wood"), ("usd/studio.usda", "glossy_plastic"),
                                            ("usd/studio_scene.usdz", "checker_wood")])
def test_render_gives_the_image_the_command_writes(work, path, material):
    from mtlstudio.images import read_image, write_image

    assert main(["render", path, "-m", material, "--size", "32", "-o", "cli.exr"]) == 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        img = mtlstudio.render(path, material, size=32, output="api.exr")
    write_image("mine.exr", img)
    cli = read_image("cli.exr").pixels
    assert np.array_equal(read_image("api.exr").pixels, cli) and np.array_equal(read_image("mine.exr").pixels, cli)


def test_batches_return_what_they_wrote_and_diagnostics(work):
    (work / "bad.mtl").write_text("newmtl a\nKd 1 1\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = mtlstudio.to_usd(["bad.mtl", "samples/studio.mtl", "nope.mtl", "usd/studio.usda"], "o")
    assert list(res) == res.written == [os.path.join("o", "bad.usda"), os.path.join("o", "studio.usda"),
                                        os.path.join("o", "studio-2.mtl")]
    assert [(d.path, d.line, d.col, d.code) for d in res.failures] == [("nope.mtl", 0, 0, ""),
                                                                       ("bad.mtl", 2, 4, "arity")]
    assert res.failed == 2 and res.status == 1
    assert all(d.severity == "note" and "customData" in d.message for d in res.notes)
    assert [d.path for d in res.warnings] == ["usd/studio.usda"]  # (taken: written as studio-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        thumbs = mtlstudio.thumbnails(["samples", "usd/studio_scene.usdz", "samples/textures/checker_diffuse.png"],
                                      "t", size=16)
    assert len(thumbs) == 14 and thumbs.failed == 1  # (12 materials, the OBJ, the USD asset)
    assert os.path.join("t", "studio_scene-2.png") in thumbs
    (wrong,) = thumbs.failures
    assert (wrong.path, wrong.code) == ("samples/textures/checker_diffuse.png", "wrong-kind")


def _tree(folder) -> dict:
    out = {}
    for dirpath, _, names in os.walk(folder):
        for n in names:
            p = os.path.join(dirpath, n)
            out[os.path.relpath(p, folder)] = open(p, "rb").read()
    return out


def test_a_folder_gives_the_same_files_from_the_command_and_the_api(work, capsys):
    """thumbs and convert of a folder (MTL and OBJ inside): the same files, byte for byte, and the
    same findings, from the command line and from the API."""
    assert main(["thumbs", "samples", "-o", "cli-t", "--size", "16", "--jobs", "1", "--sheet"]) == 0
    said = capsys.readouterr().err.splitlines()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = mtlstudio.thumbnails(["samples"], "api-t", size=16, jobs=1, sheet=True)
    assert _tree("cli-t") == _tree("api-t") and len(res) == len(_tree("api-t"))
    assert [d.format(d.path) for d in res.diagnostics] == said
    assert main(["convert", "samples", "-o", "cli-u", "--jobs", "1"]) == 0
    said = capsys.readouterr().err.splitlines()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = mtlstudio.to_usd(["samples"], "api-u", jobs=1)
    assert _tree("cli-u") == _tree("api-u") and {"studio.usda", "studio_scene.usda"} <= set(_tree("api-u"))
    assert [d.format(d.path) for d in res.diagnostics] == said
