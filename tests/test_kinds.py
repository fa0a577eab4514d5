"""One registry of file kinds (mtlstudio/kinds.py): by suffix, by content where the suffix says
nothing, and one clear refusal for a file a command does not take, from the command line and the API."""

from __future__ import annotations

import os
import shutil
import warnings

import pytest

from helpers import SAMPLES
from mtlstudio import kinds
from mtlstudio.cli import main

STUDIO = os.path.join(SAMPLES, "studio.mtl")


@pytest.mark.parametrize("name, kind", [
    ("a.mtl", "mtl"), ("A.MTL", "mtl"), ("m.obj", "obj"), ("x.usd", "usd"), ("x.usda", "usd"), ("x.USDC", "usd"),
    ("x.usdz", "usd"), ("t.png", "image"), ("t.JPEG", "image"), ("t.hdr", "image"), ("t.exr", "image"),
])
def test_the_suffix_names_the_kind(tmp_path, name, kind):
    assert kinds.kind_of(str(tmp_path / name)) == kind  # (the file need not exist)


@pytest.mark.parametrize("head, kind", [
    (b"PXR-USDC\x00\x00", "usd"), (b"#usda 1.0\n(\n)\n", "usd"), (b"\x89PNG\r\n\x1a\n\x00\x00", "image"),
    (b"\xff\xd8\xff\xe0", "image"), (b"v/1\x01\x02", "image"), (b"#?RADIANCE\n", "image"),
    (b"# made by hand\n\nnewmtl a\nKd 1 1 1\n", "mtl"), (b"# Blender\nmtllib a.mtl\no Cube\nv 1 2 3\n", "obj"),
    (b"v 0 0 0\nf 1 1 1\n", "obj"), (b"hello\n", None), (b"\x00\x01\x02", None), (b"", None),
])
def test_without_a_suffix_the_content_tells(tmp_path, head, kind):
    p = tmp_path / "noext"
    p.write_bytes(head)
    assert kinds.kind_of(str(p)) == kind
    assert kinds.kind_of(str(p), default="mtl") == (kind or "mtl")


def test_a_zip_is_a_usdz_only_when_its_first_member_is_a_layer(tmp_path):
    import zipfile

    for first, kind in (("scene.usdc", "usd"), ("readme.txt", None)):
        p = tmp_path / f"pkg-{kind}"
        with zipfile.ZipFile(p, "w") as z:
            z.writestr(first, b"x")
        assert kinds.kind_of(str(p)) == kind


def test_a_fifo_is_not_read_to_find_its_kind(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert kinds.kind_of(str(fifo), default="mtl") == "mtl"  # (returns at once: nothing opened for reading waits)


def test_the_refusals_say_what_the_command_takes():
    assert kinds.refusal("dump", "usd") == "dump takes .mtl files, not a USD file"
    assert kinds.refusal("thumbs", "image") == "thumbs takes .mtl, .obj and USD files, not an image"
    assert kinds.refusal("check", "image") == "check takes .mtl, .obj and USD files, not an image"
    assert kinds.refusal("render", "obj") == "render takes .mtl and USD files, not an OBJ model"


def test_thumbs_of_a_broken_usdz_says_so_and_goes_on(tmp_path, capsys):
    usdz = tmp_path / "asset.usdz"
    usdz.write_bytes(b"PK\x03\x04" + b"\x00" * 40)
    assert main(["thumbs", str(usdz), STUDIO, "-o", str(tmp_path / "out"), "--size", "16", "--jobs", "1"]) == 1
    err = capsys.readouterr().err
    assert f"{usdz}: error: cannot read the USD file (" in err, err
    assert "NUL bytes" not in err and "Traceback" not in err
    assert (tmp_path / "out" / "studio" / "matte_clay.png").is_file()  # the batch went on


def test_check_and_convert_of_an_image_are_refused(tmp_path, capsys):
    png = os.path.join(SAMPLES, "textures", "checker_diffuse.png")
    assert main(["check", png]) == 1
    assert f"{png}:1:1: error: check takes .mtl, .obj and USD files, not an image [wrong-kind]" in capsys.readouterr().out
    assert main(["convert", png, "-o", str(tmp_path / "u")]) == 1
    assert "convert takes .mtl, .obj and USD files, not an image [wrong-kind]" in capsys.readouterr().err


def test_render_of_an_obj_is_refused_and_the_api_says_the_same(tmp_path, capsys):
    import mtlstudio

    obj = os.path.join(SAMPLES, "studio_scene.obj")
    assert main(["render", obj, "-o", str(tmp_path / "x.png")]) == 1
    said = "render takes .mtl and USD files, not an OBJ model"
    assert said in capsys.readouterr().err
    with pytest.raises(mtlstudio.MtlstudioError, match=said):
        mtlstudio.render(obj)


def test_a_library_without_a_suffix_is_read_by_its_content(tmp_path, capsys):
    lib = tmp_path / "materials"
    shutil.copy(STUDIO, lib)
    shutil.copytree(os.path.join(SAMPLES, "textures"), tmp_path / "textures")
    assert main(["check", str(lib)]) == 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import mtlstudio

        assert mtlstudio.render(str(lib), "glossy_plastic", size=8).shape == (8, 8, 4)
