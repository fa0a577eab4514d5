"""The Python API: every example of docs/api.md runs (in a folder holding a copy of samples/), and
the names the issue promised behave as documented."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest

import mtlstudio
from helpers import ROOT, SAMPLES

DOC = os.path.join(ROOT, "docs", "api.md")


def _examples() -> list[str]:
    with open(DOC, encoding="utf-8") as f:
        return re.findall(r"```python\n(.*?)```", f.read(), re.S)


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    shutil.copytree(SAMPLES, tmp_path / "samples", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _expected(code: str) -> dict[int, str]:
    """line number -> the output its ``print`` is documented to show (``# → text``)."""
    return {i: line.split("# →", 1)[1].strip() for i, line in enumerate(code.splitlines(), 1) if "# →" in line}


def _matches(shown: str, expected: str) -> bool:
    return re.fullmatch(".*".join(re.escape(part) for part in expected.split("...")), shown) is not None


@pytest.mark.parametrize("k", range(len(_examples())))
def test_every_example_of_the_api_page_runs_and_prints_what_it_says(k, workdir):
    """Each example runs, and each ``print`` shows what its ``# →`` comment says (a ``print`` with
    no such comment fails: the page must say what it prints)."""
    code = _examples()[k]
    name = f"docs/api.md example {k + 1}"
    expected, shown = _expected(code), []

    def checked_print(*args, sep=" ", end="\n", **_):
        frame = sys._getframe(1)
        assert frame.f_code.co_filename == name, "only the example's own prints are checked"
        shown.append((frame.f_lineno, sep.join(str(a) for a in args)))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exec(compile(code, name, "exec"), {"__name__": "__example__", "print": checked_print})
    for line, text in shown:
        assert line in expected, f"{name}, line {line}: print without a '# →' comment (it showed {text!r})"
        assert _matches(text, expected[line]), f"{name}, line {line}: showed {text!r}, the page says {expected[line]!r}"
    assert {line for line, _ in shown} >= set(expected), f"{name}: a documented print never ran"


def test_a_wrong_output_on_the_page_would_fail():
    assert _matches("(64, 64, 4) (32, 32, 4)", "(64, 64, 4) (32, 32, 4)")
    assert _matches("broken.mtl:2:4: error: x [arity]", "broken.mtl:... [...]")
    assert not _matches("(64, 64, 4)", "(32, 32, 4)") and not _matches("x [arity] extra", "x [...]y")


def test_load_edit_save_is_a_minimal_diff(workdir):
    import mtlstudio

    before = open("samples/studio.mtl", "rb").read()
    lib = mtlstudio.load("samples/studio.mtl")
    assert [m.name for m in lib.materials][:2] == ["matte_clay", "glossy_plastic"]
    lib["glossy_plastic"].set("Ns", 250)
    assert lib.save("out.mtl") == "out.mtl"
    after = open("out.mtl", "rb").read()
    changed = [(a, b) for a, b in zip(before.splitlines(), after.splitlines()) if a != b]
    assert changed == [(b"Ns 96", b"Ns 250")]
    lib.save()  # in place
    assert open("samples/studio.mtl", "rb").read() == after
    with pytest.raises(KeyError):
        lib["nope"]


def test_check_gives_diagnostics_with_their_path(workdir):
    import mtlstudio

    open("b.mtl", "w").write("newmtl a\nKd 1 1\nmap_Kd gone.png\n")
    diags = mtlstudio.check("b.mtl")
    assert [(d.path, d.line, d.col, d.severity, d.code) for d in diags] == [
        ("b.mtl", 2, 4, "error", "arity"), ("b.mtl", 3, 8, "warning", "texture-missing")]
    assert isinstance(diags[0], mtlstudio.Diagnostic) and diags[0].message


def test_render_matches_the_cli_image(workdir):
    import mtlstudio
    from mtlstudio.images import read_image, write_image

    img = mtlstudio.render("samples/studio.mtl", "glossy_plastic", size=64)
    assert img.shape == (64, 64, 4) and img.dtype == np.float32 and np.isfinite(img).all()
    assert img[0, 0, 3] == 0.0 and img[32, 32, 3] == 1.0  # background transparent, sphere opaque
    assert img[8:20, 40:56, :3].mean() > img[44:56, 8:20, :3].mean()  # lit from the upper right: row 0 on top
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "render", "samples/studio.mtl", "-m", "glossy_plastic",
                        "--size", "64", "-o", "cli.png"], capture_output=True)
    assert r.returncode == 0, r.stderr
    write_image("api.png", img)
    assert np.array_equal(read_image("api.png").pixels, read_image("cli.png").pixels)
    with pytest.raises(mtlstudio.MtlstudioError, match="no material named 'nope'"):
        mtlstudio.render("samples/studio.mtl", "nope", size=8)


def test_to_usd_from_usd_and_thumbnails_return_what_they_wrote(workdir):
    import mtlstudio

    usd = mtlstudio.to_usd(["samples/studio_scene.obj"], "out", format="usdz")
    assert usd == [os.path.join("out", "studio_scene.usdz")] and os.path.isfile(usd[0])
    back = mtlstudio.from_usd(usd[0], "back")
    assert back == [os.path.join("back", "studio_scene.mtl")]
    assert "glossy_plastic" in mtlstudio.load(back[0])
    pngs = mtlstudio.thumbnails(["samples/studio.mtl"], "thumbs", size=32, sheet=True)
    assert len(pngs) == 13 and all(os.path.isfile(p) for p in pngs)
    assert pngs[-1] == os.path.join("thumbs", "studio.png")
    with pytest.raises(mtlstudio.MtlstudioError):
        mtlstudio.from_usd("samples/studio.mtl", "back")


def test_a_bad_input_is_a_warning_or_one_batch_error(workdir):
    import mtlstudio

    open("bad.mtl", "w").write("newmtl a\nKd 1 1\n")
    with pytest.warns(mtlstudio.MtlstudioWarning, match="bad.mtl:2:4: error"):
        written = mtlstudio.to_usd(["bad.mtl", "nope.mtl", "samples/studio.mtl"], "o1")
    # a library with an error is still written from what it says readably; a missing one is not
    assert written == [os.path.join("o1", "bad.usda"), os.path.join("o1", "studio.usda")]
    with pytest.raises(mtlstudio.BatchError) as e:
        mtlstudio.to_usd(["nope.mtl", "samples/studio.mtl"], "o2", errors="raise")
    assert e.value.written == [os.path.join("o2", "studio.usda")]
    (failure,) = e.value.failures
    assert isinstance(failure, mtlstudio.Diagnostic)
    assert (failure.path, failure.severity, failure.message) == ("nope.mtl", "error", "no such file, folder or match")


def test_import_mtlstudio_stays_light():
    code = "import sys, mtlstudio; assert not {'numpy', 'pxr', 'moderngl'} & set(sys.modules), sorted(sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


def test_help_lists_the_api():
    import pydoc

    import mtlstudio

    text = pydoc.render_doc(mtlstudio, renderer=pydoc.plaintext)
    for name in ("load", "check", "render", "to_usd", "from_usd", "thumbnails", "Library", "Diagnostic"):
        assert name in text


STUDIO_MTL = os.path.join(SAMPLES, "studio.mtl")


def test_the_environment_keywords_are_the_flags(tmp_path):
    """env=, env_rotate=, env_intensity=, background=, lights=[] and ambient="env" in the API give what
    the command line's flags give (same pixels)."""
    from gl_helpers import gpu
    from mtlstudio.cli import main
    from mtlstudio.images import read_image

    gpu()
    kw = dict(size=32, model="usdpreviewsurface", env="studio", env_rotate=45.0, env_intensity=0.5,
              background="grey", lights=[])
    img = mtlstudio.render(STUDIO_MTL, "pbr_copper", **kw)
    out = tmp_path / "c.exr"
    assert main(["render", STUDIO_MTL, "-m", "pbr_copper", "--size", "32", "--model",
                 "usdpreviewsurface", "--env", "studio", "--env-rotate", "45", "--env-intensity", "0.5",
                 "--background", "grey", "--light", "none", "-o", str(out)]) == 0
    assert np.array_equal(img, read_image(str(out)).pixels[::-1])
    assert np.allclose(img[0, 0], (0.18, 0.18, 0.18, 1.0))
    dark = mtlstudio.render(STUDIO_MTL, "pbr_copper", size=32, model="usdpreviewsurface", env="none",
                            lights=[], ambient=(0.0, 0.0, 0.0))
    assert dark[..., :3].max() == 0.0  # no light at all
    with pytest.raises(mtlstudio.OptionError, match="background"):
        mtlstudio.render(STUDIO_MTL, background="purple")
    amb = mtlstudio.render(STUDIO_MTL, "matte_clay", size=16, ambient="env", lights=[])
    assert amb[8, 8, :3].max() > 0.0


def test_the_specular_keyword(tmp_path):
    from pxr import Usd, UsdShade

    for mode, expect in (("fitted", 4.47 * 0.6 * (2 / 98) ** 1.25), ("literal", 0.6)):
        out = mtlstudio.to_usd([STUDIO_MTL], str(tmp_path / mode), specular=mode)
        assert out
        stage = Usd.Stage.Open(out[0])
        sh = UsdShade.Shader(stage.GetPrimAtPath("/studio/Materials/glossy_plastic/PreviewSurface"))
        assert sh.GetInput("specularColor").Get()[0] == pytest.approx(expect, rel=1e-5)
