"""`mtlstudio render`: the command, its outputs and its refusals."""

from __future__ import annotations

import os

import numpy as np
import OpenImageIO as oiio
import pytest

from gl_helpers import gpu
from helpers import STUDIO, corpus_file
from mtlstudio.cli import main


def read(path):
    buf = oiio.ImageBuf(str(path))
    return buf.spec(), buf.get_pixels(oiio.FLOAT)


@pytest.fixture(autouse=True)
def _needs_gl():
    gpu()


def test_png_is_srgb_with_alpha(tmp_path, capsys):
    out = tmp_path / "a.png"
    assert main(["render", STUDIO, "--material", "glossy_plastic", "-o", str(out), "--size", "64"]) == 0
    spec, px = read(out)
    assert (spec.width, spec.height, spec.nchannels) == (64, 64, 4)
    assert px[0, 0, 3] == 0 and px[32, 32, 3] == 1  # transparent background, opaque sphere


def test_exr_is_linear_float_rgba_and_matches_png(tmp_path):
    png, exr = tmp_path / "a.png", tmp_path / "a.exr"
    for out in (png, exr):
        assert main(["render", STUDIO, "-m", "glossy_plastic", "-o", str(out), "--size", "48"]) == 0
    spec, lin = read(exr)
    assert spec.format == oiio.FLOAT and spec.nchannels == 4
    _, srgb = read(png)
    c = np.clip(lin[24, 24, :3], 0, 1)
    enc = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    assert np.allclose(enc, srgb[24, 24, :3], atol=1 / 255 + 1e-6)


def test_hdr_survives_in_exr_and_clamps_in_png(tmp_path):
    mtl = tmp_path / "hdr.mtl"
    mtl.write_bytes(b"newmtl hot\nKe 8 4 2\nKd 0 0 0\nillum 1\n")
    assert main(["render", str(mtl), "-o", str(tmp_path / "h.exr"), "--size", "16"]) == 0
    assert main(["render", str(mtl), "-o", str(tmp_path / "h.png"), "--size", "16"]) == 0
    assert read(tmp_path / "h.exr")[1][8, 8, 0] == pytest.approx(8.0, rel=1e-5)
    assert read(tmp_path / "h.png")[1][8, 8, 0] == 1.0


def test_reference_and_gpu_agree_from_the_cli(tmp_path):
    args = ["render", STUDIO, "-m", "glossy_plastic", "--size", "64", "--light", "point:2,2,2:1,1,1:1,0,0.1",
            "--light", "directional:-1,0,1:0.3,0.3,0.3", "--ambient", "0.2,0.2,0.2"]
    assert main(args + ["-o", str(tmp_path / "g.exr")]) == 0
    assert main(args + ["--reference", "-o", str(tmp_path / "r.exr")]) == 0
    g, r = read(tmp_path / "g.exr")[1], read(tmp_path / "r.exr")[1]
    inner = (g[..., 3] == 1) & (r[..., 3] == 1)
    assert np.percentile(np.abs(g - r)[inner], 99) < 2e-3


def test_every_option(tmp_path):
    out = tmp_path / "o.jpg"
    assert main(["render", STUDIO, "-m", "bumpy_stone", "-o", str(out), "--size", "40", "--mesh", "cube",
                 "--scale", "1,0.5,1", "--camera", "2,2,3", "--fov", "35", "--shading", "flat", "--model", "phong",
                 "--msaa", "4", "--energy-normalized", "--filter", "bilinear",
                 "--light", "spot:0,3,3:0,-1,-1:1,1,1:10,25:1,0,0.05"]) == 0
    spec, _ = read(out)
    assert spec.nchannels == 3


def test_obj_mesh_from_the_corpus(tmp_path):
    obj = corpus_file("trimesh/fuze/fuze.obj")
    mtl = corpus_file("trimesh/fuze/fuze.obj.mtl")
    assert main(["render", mtl, "-o", str(tmp_path / "f.png"), "--mesh", obj, "--size", "64"]) == 0


def test_missing_texture_warns_and_still_renders(tmp_path, capsys):
    mtl = corpus_file("threejs/male02/male02.mtl")
    assert main(["render", mtl, "-o", str(tmp_path / "m.png"), "--size", "16"]) == 0
    assert "using a fallback" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["-m", "nope"], "no material named 'nope'"),
    (["--light", "laser:1,2,3"], "directional, point or spot"),
    (["--light", "point:1,2"], "expected 3 numbers"),
    (["--light", "directional:nan,1,1"], "finite"),
    (["--camera", "1,2"], "expected 3 numbers"),
    (["--fov", "200"], "--fov"),
    (["--mesh", "nowhere.obj"], "--mesh"),
])
def test_refusals(tmp_path, capsys, argv, message):
    out = tmp_path / "x.png"
    assert main(["render", STUDIO, "-o", str(out), "--size", "8", *argv]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_bad_output_extension(tmp_path, capsys):
    assert main(["render", STUDIO, "-o", str(tmp_path / "x.gif")]) == 1
    assert "unknown image format" in capsys.readouterr().err


def test_mtl_with_errors_is_refused(tmp_path, capsys):
    mtl = tmp_path / "bad.mtl"
    mtl.write_bytes(b"newmtl a\nKd 1 1\n")
    assert main(["render", str(mtl), "-o", str(tmp_path / "x.png")]) == 1
    assert "[arity]" in capsys.readouterr().err


def test_output_is_deterministic(tmp_path):
    for name in ("a.png", "b.png"):
        assert main(["render", STUDIO, "-m", "checker_wood", "-o", str(tmp_path / name), "--size", "32"]) == 0
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


@pytest.mark.parametrize("lines, says", [
    (b"Kd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 0\nillum 2\n", "Ns 0 (written, or by default) with Ks above 0"),
    (b"Kd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 0.5\nillum 2\n", "Ns 0.5 (below 1) with Ks above 0"),
    (b"Kd 0.8 0.8 0.8\nd 0\nillum 4\n", "the material is invisible"),
])
def test_render_says_when_the_preview_would_mislead(tmp_path, capsys, lines, says):
    from mtlstudio.cli import main

    p = tmp_path / "m.mtl"
    p.write_bytes(b"newmtl m\n" + lines)
    assert main(["render", str(p), "--size", "16", "--reference", "-o", str(tmp_path / "x.png")]) == 0
    assert says in capsys.readouterr().err


def test_a_tinkercad_illum_0_0_renders_and_exits_0(tmp_path, capsys):
    from mtlstudio.cli import main

    p = tmp_path / "tinkercad.mtl"
    p.write_bytes(b"newmtl color_1\nKd 0.2 0.5 0.9\nillum 0.0\n")
    assert main(["check", str(p)]) == 0
    assert "illum 0.0 read as the integer 0 [integral-float]" in capsys.readouterr().out
    assert main(["render", str(p), "--size", "16", "--reference", "-o", str(tmp_path / "x.png")]) == 0
    assert main(["convert", str(p), "-o", str(tmp_path / "u"), "--jobs", "1"]) == 0


def test_an_unknown_texture_option_keeps_the_map(tmp_path):
    from mtlstudio import parse
    from mtlstudio.mtl.check import check_document

    doc = parse(b"newmtl m\nmap_Kd -colorspace sRGB -s 2 2 tex.png\nbump -colorspace linear -bm 0.5 h.png\n")
    m = doc.materials[0]
    assert m.get("map_Kd").path == "tex.png" and m.get("map_Kd").option("s")[:2] == (2.0, 2.0)
    assert m.get("bump").path == "h.png" and m.get("bump").option("bm") == 0.5
    assert {d.code: d.severity for d in check_document(doc)} == {"unknown-option": "warning"}


def test_one_bad_statement_never_makes_a_file_unusable(tmp_path, capsys):
    """A statement that cannot be read is reported and skipped; render, thumbs and convert write
    every material they can read, and exit 1 because the input has an error."""
    from mtlstudio.cli import main

    p = tmp_path / "odd.mtl"
    p.write_bytes(b"newmtl good\nKd 0.2 0.6 0.2\nKs 1 1\nNs 40\nnewmtl other\nKd 0.9 0.1 0.1\n")
    assert main(["render", str(p), "--size", "16", "--reference", "-o", str(tmp_path / "x.png")]) == 1
    assert (tmp_path / "x.png").is_file()
    assert main(["thumbs", str(p), "-o", str(tmp_path / "t"), "--size", "16", "--jobs", "1"]) == 1
    assert sorted(os.listdir(tmp_path / "t" / "odd")) == ["good.png", "other.png"]
    assert main(["convert", str(p), "-o", str(tmp_path / "u"), "--jobs", "1"]) == 1
    assert "other" in (tmp_path / "u" / "odd.usda").read_text()
    err = capsys.readouterr().err
    assert err.count(f"{p}:3:4: error: Ks expects 1 or 3 numbers, got 2 [arity]") == 3 and "skipped" not in err


def test_a_texture_named_by_the_authors_absolute_path_is_found_beside_the_mtl(tmp_path, capsys):
    """``map_Kd C:\\Users\\...\\tex_0.png`` (as exporters write it) with tex_0.png beside the MTL: the
    preview and the export use that file and say so once each; check warns [texture-beside]."""
    from mtlstudio.images import read_image, write_image

    red = np.zeros((4, 4, 4), np.float32)
    red[..., 0] = red[..., 3] = 1.0
    write_image(str(tmp_path / "tex_0.png"), red)
    mtl = tmp_path / "m.mtl"
    mtl.write_bytes(b"newmtl m\nKd 1 1 1\nKs 0 0 0\nmap_Kd C:\\Users\\me\\mesh\\tex_0.png\n")
    assert main(["render", str(mtl), "-o", str(tmp_path / "x.png"), "--size", "32"]) == 0
    err = capsys.readouterr().err
    assert err.count("not where the path says; the file of that name beside the MTL is used") == 1
    px = read_image(str(tmp_path / "x.png")).pixels[16, 16]
    assert px[0] > 3 * max(px[1], px[2])  # red: the texture was read
    assert main(["convert", str(mtl), "-o", str(tmp_path / "u")]) == 0
    assert "beside the MTL is used (tex_0.png)" in capsys.readouterr().err
    assert "tex_0.png" in (tmp_path / "u" / "m.usda").read_text()
    assert main(["check", str(mtl)]) == 0
    assert "[texture-beside]" in capsys.readouterr().out


def test_a_size_the_machine_cannot_draw_is_a_clear_error(capsys, monkeypatch):
    """Hardening G5: render --size 16384 was 'internal error: the framebuffer is not complete' on
    llvmpipe and a MemoryError with --reference; both are now one usage line, exit 1."""
    import math
    import os

    from gl_helpers import gpu
    from mtlstudio.cli import main
    from mtlstudio.preview import reference

    have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    too_big = int(math.sqrt(have / reference.BYTES_PER_PIXEL)) + 64
    with pytest.raises(ValueError, match="use a --size of"):
        reference.check_memory(too_big)
    reference.check_memory(512)  # (an ordinary size passes)
    r = gpu()

    def refuse(*a, **k):
        raise RuntimeError("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")

    monkeypatch.setattr(r, "_fbos", {})
    monkeypatch.setattr(r.ctx, "framebuffer", refuse)
    code = main(["render", STUDIO, "--size", "96", "-o", "/tmp/never-written.png"])
    err = capsys.readouterr().err
    assert code == 1 and "more than this GPU can draw at once" in err and "internal error" not in err
