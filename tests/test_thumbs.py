"""`mtlstudio thumbs`: layout, names, formats, batches, determinism, golden images."""

from __future__ import annotations

import io
import os

import numpy as np
import pytest

from gl_helpers import gpu
from golden_helpers import compare, read8
from helpers import SAMPLES, STUDIO, corpus_params, model_with_library_elsewhere
from mtlstudio import fileio
from mtlstudio.batch import thumbs
from mtlstudio.cli import main

SCENE = os.path.join(SAMPLES, "studio_scene.obj")
STUDIO_NAMES = ["matte_clay", "glossy_plastic", "brushed_metal", "checker_wood", "striped_gloss", "bumpy_stone",
                "normal_tiles", "cutout_leaf", "tinted_glass", "neon_sign", "pbr_copper", "unlit_marker"]


@pytest.fixture(autouse=True)
def _needs_gl():
    gpu()


def run(*argv):
    return main(["thumbs", *argv, "--jobs", "1"])


def test_library_layout_and_sheet(tmp_path):
    out = tmp_path / "out"
    assert run(STUDIO, "-o", str(out), "--sheet", "--size", "64") == 0
    files = sorted(p.name for p in (out / "studio").iterdir())
    assert files == sorted(f"{n}.png" for n in STUDIO_NAMES)
    sheet = read8(str(out / "studio.png"))
    assert sheet.shape[0] > 3 * 64 and sheet.shape[1] > 4 * 64
    tile = read8(str(out / "studio" / "glossy_plastic.png"))
    assert tile.shape == (64, 64, 4) and tile[0, 0, 3] == 0 and tile[32, 32, 3] == 1  # alpha kept


def test_model_layout(tmp_path):
    assert run(SCENE, "-o", str(tmp_path), "--size", "64") == 0
    img = read8(str(tmp_path / "studio_scene.png"))
    assert img.shape == (64, 64, 4) and (img[..., 3] > 0).mean() > 0.1


@pytest.mark.parametrize("fmt, channels", [("jpg", 3), ("exr", 4), ("tif", 4), ("png", 4)])
def test_formats(tmp_path, fmt, channels):
    assert run(STUDIO, "-o", str(tmp_path), "--format", fmt, "--size", "32", "--sheet") == 0
    img = read8(str(tmp_path / "studio" / f"neon_sign.{fmt}"))
    assert img.shape == (32, 32, 4)  # read8 adds alpha to JPEG
    assert (tmp_path / f"studio.{fmt}").exists()


def test_folders_and_globs(tmp_path):
    assert run(SAMPLES, "-o", str(tmp_path / "a"), "--size", "16") == 0
    assert (tmp_path / "a" / "studio").is_dir() and (tmp_path / "a" / "studio_scene.png").exists()
    assert run(os.path.join(SAMPLES, "*.obj"), "-o", str(tmp_path / "b"), "--size", "16") == 0
    assert os.listdir(tmp_path / "b") == ["studio_scene.png"]


def test_output_is_deterministic_and_the_same_with_workers(tmp_path):
    for d in ("one", "two"):
        assert run(STUDIO, SCENE, "-o", str(tmp_path / d), "--size", "48", "--sheet") == 0
    assert main(["thumbs", STUDIO, SCENE, "-o", str(tmp_path / "par"), "--size", "48", "--sheet",
                 "--jobs", "2"]) == 0
    for rel in ["studio.png", "studio_scene.png"] + [f"studio/{n}.png" for n in STUDIO_NAMES]:
        one = (tmp_path / "one" / rel).read_bytes()
        assert one == (tmp_path / "two" / rel).read_bytes(), rel
        a, b = read8(str(tmp_path / "one" / rel)), read8(str(tmp_path / "par" / rel))
        assert np.abs(a - b).max() <= 2 / 255, rel  # one rasteriser thread per worker: same image


def test_bad_inputs_are_reported_and_skipped(tmp_path, capsys):
    bad = tmp_path / "bad.mtl"
    bad.write_bytes(b"newmtl a\nKd 1 1\n")
    broken = tmp_path / "broken.obj"
    broken.write_bytes(b"v 0 0 0\nf 1 2 3\n")
    code = run(str(bad), str(broken), STUDIO, str(tmp_path / "nothere.mtl"), "-o", str(tmp_path / "o"),
               "--size", "16")
    err = capsys.readouterr().err
    assert code == 1
    assert f"{bad}:2:4: error: Kd expects 1 or 3 numbers, got 2 [arity]" in err
    assert f"{broken}:2:3: error: face corner '2' refers to a missing vertex" in err
    assert "nothere.mtl: error: no such file" in err
    assert "Traceback" not in err
    assert len(os.listdir(tmp_path / "o" / "studio")) == 12


def test_names_are_safe_and_collisions_reported(tmp_path, capsys):
    lib = tmp_path / "names.mtl"
    lib.write_bytes(b"newmtl a b\nnewmtl a_b\nnewmtl A\nnewmtl a\nnewmtl ../../evil\nnewmtl con\n"
                    b"newmtl caf\xe9\nnewmtl x/y\\z\n")
    assert run(str(lib), "-o", str(tmp_path / "o"), "--size", "8") == 0
    names = sorted(os.listdir(tmp_path / "o" / "names"))
    assert names == sorted(["a_b.png", "a_b-2.png", "A.png", "a-2.png", "_.._evil.png", "_con.png",
                            "caf\u00e9.png", "x_y_z.png"]), names
    assert not (tmp_path / "evil.png").exists()
    err = capsys.readouterr().err
    assert "material 'a_b' is written as 'a_b-2'" in err and "material 'a' is written as 'a-2'" in err


def test_safe_name_function():
    assert fileio.safe_name("") == "material"
    assert fileio.safe_name("NUL.txt") == "_NUL.txt"
    assert fileio.safe_name("...") == "material"


def test_progress_bar_only_on_a_terminal():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        p = thumbs.Progress(4, stream)
        for _ in range(4):
            p.step("x.png")
        p.close()
    assert "4/4" in tty.getvalue() and "#" * 30 in tty.getvalue()
    assert pipe.getvalue() == ""


def test_usage_errors(tmp_path, capsys):
    assert main(["thumbs", STUDIO, "-o", str(tmp_path), "--light", "laser:1"]) == 2
    assert main(["thumbs", STUDIO, "-o", str(tmp_path), "--size", "2"]) == 2
    assert main(["thumbs", STUDIO, "-o", str(tmp_path), "--mesh", "nothere.obj"]) == 2


@pytest.mark.parametrize("path", corpus_params("**/*.obj"))
def test_corpus_models(tmp_path, path):
    assert run(path, "-o", str(tmp_path), "--size", "32") == 0


@pytest.mark.parametrize("name", ["glossy_plastic", "checker_wood", "normal_tiles", "cutout_leaf", "neon_sign"])
def test_golden_material(tmp_path, update_golden, name):
    assert run(STUDIO, "-o", str(tmp_path), "--size", "128") == 0
    compare(str(tmp_path / "studio" / f"{name}.png"), f"studio_{name}.png", update_golden)


def test_golden_model_and_sheet(tmp_path, update_golden):
    assert run(STUDIO, SCENE, "-o", str(tmp_path), "--size", "128", "--sheet") == 0
    compare(str(tmp_path / "studio_scene.png"), "studio_scene.png", update_golden)
    compare(str(tmp_path / "studio.png"), "studio_sheet.png", update_golden)


def test_golden_metric_catches_a_change(tmp_path):
    import OpenImageIO as oiio

    base = os.path.join(os.path.dirname(__file__), "golden", "studio_glossy_plastic.png")
    px = read8(base)
    px[40:60, 40:60, :3] = 1.0 - px[40:60, 40:60, :3]  # a visible blotch
    out = oiio.ImageOutput.create(str(tmp_path / "x.png"))
    out.open(str(tmp_path / "x.png"), oiio.ImageSpec(px.shape[1], px.shape[0], 4, oiio.UINT8))
    out.write_image(px.astype(np.float32))
    out.close()
    with pytest.raises(AssertionError, match="of pixels off by more than"):
        compare(str(tmp_path / "x.png"), "studio_glossy_plastic.png", False)


def test_textures_are_found_next_to_a_library_in_another_folder(tmp_path, capsys):
    obj = model_with_library_elsewhere(tmp_path)
    assert run(str(obj), "-o", str(tmp_path / "out"), "--size", "32", "--allow-outside") == 0
    err = capsys.readouterr().err
    assert "c.png" not in err and "d.png" not in err and "fallback" not in err  # read, not the checker
    img = read8(str(tmp_path / "out" / "m.png"))
    assert (img[..., 3] > 0).mean() > 0.05


def test_a_worker_that_dies_fails_only_its_jobs(tmp_path, monkeypatch):
    import time

    from helpers import dying_worker

    from mtlstudio.options import ThumbnailOptions

    opts = ThumbnailOptions(size=16)
    jobs, problems, _, _ = thumbs.plan([STUDIO], str(tmp_path), opts)
    assert not problems
    died = tmp_path / "died"
    monkeypatch.setenv("MTLSTUDIO_TEST_DIED", str(died))
    real = thumbs.run_job

    def waiting(job):  # this process starts only once the worker has taken its job and died
        deadline = time.monotonic() + 60
        while not died.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        return real(job)

    monkeypatch.setattr(thumbs, "run_job", waiting)
    thumbs.worker_init(opts, 2)
    results = thumbs.run_jobs(jobs, opts, thumbs.Progress(len(jobs), io.StringIO()), workers=2, worker=dying_worker)
    failed = [r for r in results if not r.ok]
    assert len(failed) == 1 and failed[0].error == "its worker process stopped unexpectedly"
    assert sum(r.ok for r in results) == len(jobs) - 1


def test_batch_leaves_the_switch_interval_as_it_was(tmp_path):
    import sys

    before = sys.getswitchinterval()
    assert run(STUDIO, "-o", str(tmp_path), "--size", "16") == 0
    assert sys.getswitchinterval() == before


def test_the_default_jobs_follow_the_batch():
    from mtlstudio.batch import inputs
    from mtlstudio.batch.jobs import Job
    from mtlstudio.options import ThumbnailOptions as Options

    small = [Job("material", STUDIO, "x.png", i) for i in range(12)]
    large = [Job("material", STUDIO, "x.png", i) for i in range(600)]
    assert thumbs.default_jobs(small, Options(), cores=8) == 1  # a worker would cost more than it saves
    assert thumbs.default_jobs(large, Options(), cores=2) == 2
    assert thumbs.default_jobs(large[:3], Options(size=4096), cores=8) == 3  # never more than the jobs
    assert inputs.default_jobs([STUDIO] * 48, seconds_per_item=0.010, seconds_per_mb=0.060, cores=2) == 1
    assert inputs.default_jobs([STUDIO] * 1000, seconds_per_item=0.010, seconds_per_mb=0.060, cores=2) == 2


def test_more_jobs_than_images_start_no_idle_worker(tmp_path, monkeypatch):
    started = []
    real = thumbs.run_jobs

    def spy(jobs, opts, progress, **kw):
        started.append(kw["workers"])
        return real(jobs, opts, progress, **kw)

    monkeypatch.setattr(thumbs, "run_jobs", spy)
    (tmp_path / "two.mtl").write_bytes(b"newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n")
    assert main(["thumbs", str(tmp_path / "two.mtl"), "-o", str(tmp_path / "out"), "--size", "16",
                 "--jobs", "40"]) == 0
    assert started == [2]


def test_sheet_labels_fit_their_cells_with_an_ellipsis():
    from mtlstudio.batch.sheet import Layout

    lay = Layout(4, 64)
    short, long = "clay", "a_very_long_material_name_from_an_exporter_that_never_ends"
    assert lay.fit(short) == short
    cut = lay.fit(long)
    assert cut.endswith("...") and long.startswith(cut[:-3]) and len(cut) < len(long)
    room = lay.cw - lay.pad
    assert lay.font.getlength(cut) <= room < lay.font.getlength(long[: len(cut) - 2] + "...")  # one more: too long


@pytest.mark.parametrize("fmt", ["png", "exr", "jpg"])
def test_sheet_from_the_written_files(tmp_path, fmt):
    """A sheet is put together from the files (what another process wrote), one row at a time."""
    from mtlstudio.batch import sheet
    from mtlstudio.images import read_image

    lib = tmp_path / "lib.mtl"
    lib.write_bytes(b"".join(b"newmtl m%d\nKd %g 0.5 0.2\n" % (i, i / 5) for i in range(5)))
    assert run(str(lib), "-o", str(tmp_path / "out"), "--size", "32", "--format", fmt) == 0
    files = sorted(str(p) for p in (tmp_path / "out" / "lib").iterdir())
    sheet.forget_tiles()
    sheet.write_sheet(str(tmp_path / f"s.{fmt}"), files, [os.path.basename(f) for f in files], 32)
    img = read_image(str(tmp_path / f"s.{fmt}"))
    lay = sheet.Layout(5, 32)
    assert img.pixels.shape[:2] == (lay.height, lay.width)


def test_sheet_adds_little_and_keeps_no_tiles(tmp_path):
    from mtlstudio.batch import sheet

    lib = tmp_path / "lib.mtl"
    lib.write_bytes(b"".join(b"newmtl m%d\nKd 0.5 0.5 0.2\n" % i for i in range(6)))
    assert run(str(lib), "-o", str(tmp_path / "out"), "--size", "16", "--sheet") == 0
    assert (tmp_path / "out" / "lib.png").is_file() and sheet.kept_bytes() == 0


def test_a_large_batch_with_workers_and_a_sheet_ends_cleanly_under_faulthandler(tmp_path):
    """Issue 18 reported one libc segfault at the end of a 3000-material --jobs 2 --sheet batch
    (not reproduced since: 8 runs of 3000); this batch runs with faulthandler on, so a crash in
    any process prints its stack and fails here (the same size as the report)."""
    import subprocess
    import sys

    lib = tmp_path / "big.mtl"
    lib.write_text("".join(f"newmtl m{i}\nKd {i % 10 / 10} 0.5 0.5\nKs 0.5 0.5 0.5\nNs {i % 300 + 1}\n"
                           for i in range(3000)))
    r = subprocess.run([sys.executable, "-X", "faulthandler", "-m", "mtlstudio", "thumbs", str(lib), "-o",
                        str(tmp_path / "out"), "--size", "8", "--jobs", "2", "--sheet"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "Fatal Python error" not in r.stderr and "Segmentation" not in r.stderr, \
        r.stderr[-3000:]
    assert len(os.listdir(tmp_path / "out" / "big")) == 3000 and (tmp_path / "out" / "big.png").stat().st_size > 0


def test_a_contact_sheet_that_cannot_be_written_fails_its_input(tmp_path, capsys):
    """The tiles are written, the sheet's place is taken by a folder: its input counts as failed."""
    lib = tmp_path / "lib.mtl"
    lib.write_text("newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n")
    out = tmp_path / "out"
    (out / "lib.png").mkdir(parents=True)
    assert run(str(lib), "-o", str(out), "--size", "16", "--sheet") == 1
    err = capsys.readouterr().err
    assert "contact sheet not written" in err and "Traceback" not in err
    assert sorted(os.listdir(out / "lib")) == ["a.png", "b.png"]


@pytest.mark.parametrize("data", [b"# Blender 4.2 MTL File: 'None'\n# www.blender.org\n", b"\n", b""])
def test_a_library_without_materials_is_a_note_not_a_failure(tmp_path, capsys, data):
    """Blender 4 writes header-only libraries, Roblox a 1-byte one: nothing to draw or convert, said
    in one line, exit 0 when nothing else failed (as check)."""
    lib = tmp_path / "empty.mtl"
    lib.write_bytes(data)
    assert run(str(lib), STUDIO, "-o", str(tmp_path / "t"), "--size", "16") == 0
    err = capsys.readouterr().err
    assert f"{lib}: note: the file defines no material: no thumbnails" in err and "error" not in err
    assert not (tmp_path / "t" / "empty").exists()
    assert main(["convert", str(lib), "-o", str(tmp_path / "u")]) == 0
    captured = capsys.readouterr()
    assert f"{lib}: note: the file defines no material: nothing written" in captured.err
    assert "0 file(s) written" in captured.out and not (tmp_path / "u" / "empty.usda").exists()
    assert main(["check", str(lib)]) == 0


def test_a_missing_library_is_one_line_in_thumbs_and_convert(tmp_path, capsys):
    """253 usemtl names of a library that is not there: one warning that counts them, not 254."""
    faces = b"".join(b"usemtl m%d\nf 1 2 3\n" % k for k in range(253))
    obj = tmp_path / "big.obj"
    obj.write_bytes(b"mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n" + faces)
    assert run(str(obj), "-o", str(tmp_path / "t"), "--size", "16") == 0
    said = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert said == [f"{obj}: warning: big.png: mtllib 'gone.mtl': cannot read (No such file or directory); default "
                    "material used (253 usemtl name(s) left unbound)"]
    assert main(["convert", str(obj), "-o", str(tmp_path / "u")]) == 0
    said = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert said == [f"{obj}: warning: mtllib 'gone.mtl': cannot read (No such file or directory) (253 usemtl "
                    "name(s) left unbound)"]
    (tmp_path / "gone.mtl").write_bytes(b"newmtl m0\nKd 1 0 0\n")  # now found: the names it lacks, each said
    assert main(["convert", str(obj), "-o", str(tmp_path / "u"), "--force"]) == 0
    said = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert len(said) == 252 and said[0].endswith("usemtl 'm1' is not in any mtllib: faces left unbound")


def test_environment_flags(tmp_path):
    """--env, --env-rotate, --env-intensity, --background and --light none on thumbs: the studio is
    what brushed_metal (illum 3) reflects, none leaves it unreflected; the background fills the corners."""
    import numpy as np

    from mtlstudio.images import read_image

    outs = {}
    for name, extra in (("studio", ()), ("none", ("--env", "none")),
                        ("turned", ("--env-rotate", "90", "--env-intensity", "2", "--background", "grey",
                                    "--light", "none"))):
        out = tmp_path / name
        assert run(STUDIO, "-o", str(out), "--size", "32", "--format", "exr", *extra) == 0
        outs[name] = read_image(str(out / "studio" / "brushed_metal.exr")).pixels
    assert np.abs(outs["studio"] - outs["none"]).max() > 0.05  # the reflection
    matte = [read_image(str(tmp_path / n / "studio" / "matte_clay.exr")).pixels for n in ("studio", "none")]
    assert np.array_equal(matte[0], matte[1])  # illum 1: no reflection, the same program and picture
    assert np.allclose(outs["turned"][0, 0], (0.18, 0.18, 0.18, 1.0))
    assert run(STUDIO, "-o", str(tmp_path / "bad"), "--ambient", "env", "--env", "none") == 2  # (a usage error, once)
