"""Hardening U4 / U6 / U7 (usd/guard.py): a USD file that makes usd-core crash or grow is one
clear error for that file in every command, never the end of the process; the hostile files are
made here (20,000 nested prims; bit-flipped crate files and usdz packages of our own export)."""

from __future__ import annotations

import os
import random
import subprocess
import sys

import pytest

from helpers import SAMPLES, STUDIO
from mtlstudio.cli import main


@pytest.fixture(scope="module")
def deep(tmp_path_factory) -> str:
    """20,000 nested ``def`` prims (a 330 KB usda): usd-core's parser overflows its stack."""
    p = tmp_path_factory.mktemp("deep") / "deep.usda"
    n = 20000
    p.write_text("#usda 1.0\n" + "".join(f'def "p{i}" {{\n' for i in range(n)) + "}\n" * n)
    return str(p)


def _cli(*args, env=None):
    """A command in its own process (were the guard to fail, the crash would be this process's)."""
    return subprocess.run([sys.executable, "-m", "mtlstudio", *args], capture_output=True, text=True,
                          env=dict(os.environ, **(env or {})), timeout=300)


@pytest.mark.parametrize("command", ["convert", "render", "thumbs", "check", "render --mesh"])
def test_a_file_that_crashes_usd_core_is_one_error_and_the_batch_goes_on(deep, tmp_path, command):
    usdz = tmp_path / "u" / "studio_scene.usdz"
    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "--format", "usdz", "-o", str(usdz.parent)]) == 0
    out = str(tmp_path / "out")
    args = {"convert": ["convert", deep, str(usdz), "-o", out],
            "render": ["render", deep, "-o", out + ".png"],
            "thumbs": ["thumbs", deep, str(usdz), "-o", out, "--size", "32", "--jobs", "1"],
            "check": ["check", deep],
            "render --mesh": ["render", STUDIO, "--mesh", deep, "-o", out + ".png"]}[command]
    r = _cli(*args)
    assert r.returncode == 1, (r.returncode, r.stderr)
    said = r.stderr + r.stdout
    assert "usd-core crashed reading it (SIGSEGV); not read" in said and "Traceback" not in said, said
    if command in ("convert", "thumbs"):  # the other input is done
        assert os.path.isfile(os.path.join(out, "studio_scene.mtl" if command == "convert" else "studio_scene.png"))


def test_the_memory_and_time_limits_say_which(tmp_path, capsys):
    src = tmp_path / "m.usda"
    src.write_text('#usda 1.0\ndef Xform "W" {}\n')
    r = _cli("convert", str(src), "-o", str(tmp_path / "o"), env={"MTLSTUDIO_USD_MEMORY_MB": "64"})
    assert r.returncode == 1 and "usd-core needed more than 64 MB to read it (MTLSTUDIO_USD_MEMORY_MB)" in r.stderr
    r = _cli("convert", str(src), "-o", str(tmp_path / "o"), env={"MTLSTUDIO_USD_SECONDS": "0.001"})
    assert r.returncode == 1 and "usd-core took longer than 0.001 s to read it" in r.stderr
    r = _cli("convert", str(src), "-o", str(tmp_path / "o"), env={"MTLSTUDIO_USD_SECONDS": "soon"})
    assert r.returncode == 1 and "MTLSTUDIO_USD_SECONDS" in r.stderr and "Traceback" not in r.stderr


def _mutants(data: bytes, n: int, seed: int) -> list[bytes]:
    """``n`` copies of ``data``, each with 1 to 4 bytes changed (after the first 16: the header
    stays, so usd-core reads on into the damage)."""
    rnd = random.Random(seed)
    out = []
    for _ in range(n):
        b = bytearray(data)
        for _ in range(rnd.randint(1, 4)):
            b[rnd.randrange(16, len(b))] = rnd.randrange(256)
        out.append(bytes(b))
    return out


RENDER_ALL = """
import sys, warnings
import mtlstudio
warnings.simplefilter("ignore")
for path in sys.argv[2:]:
    try:
        mtlstudio.render(path, size=16, output=sys.argv[1])
    except mtlstudio.MtlstudioError as e:
        assert "Traceback" not in str(e) and len(str(e).splitlines()) == 1, str(e)
print("alive")
"""


@pytest.mark.parametrize("fmt", ["usdc", "usdz"])
def test_bit_flipped_usd_files_never_take_the_process_down(tmp_path, fmt):
    """U6 / U7: 120 mutants of our own export converted back to MTL in one batch, all rendered by
    the API in one process and 20 thumbnailed: every one a written file or a one-line error, the process
    always alive to say so (a mutant that keeps usd-core busy is cut at 2 s: one made it allocate for
    40 s before it gave up)."""
    assert main(["convert", os.path.join(SAMPLES, "studio_scene.obj"), "--format", fmt, "-o", str(tmp_path)]) == 0
    data = (tmp_path / f"studio_scene.{fmt}").read_bytes()
    folder = tmp_path / "mutants"
    folder.mkdir()
    for i, m in enumerate(_mutants(data, 120, seed=27 + len(fmt))):
        (folder / f"m{i:03d}.{fmt}").write_bytes(m)
    files = sorted(str(p) for p in folder.iterdir())
    limits = {"MTLSTUDIO_USD_SECONDS": "2", "MTLSTUDIO_USD_MEMORY_MB": "2048"}
    for args in (["convert", *files, "-o", str(tmp_path / "back"), "--jobs", "1"],
                 ["thumbs", *files[:20], "-o", str(tmp_path / "th"), "--size", "16", "--jobs", "1"]):
        r = _cli(*args, env=limits)
        assert r.returncode in (0, 1), (r.returncode, r.stderr[-2000:])
        assert "Traceback" not in r.stderr and "written to" in r.stdout, r.stderr[-2000:]
    r = subprocess.run([sys.executable, "-c", RENDER_ALL, str(tmp_path / "r.png"), *files], capture_output=True,
                       text=True, env=dict(os.environ, **limits), timeout=600)
    assert r.returncode == 0 and r.stdout.strip() == "alive", r.stderr[-2000:]


def test_check_composes_nothing_outside_nor_waits_on_a_fifo(tmp_path, capsys):
    """U2 / U3: check (and mtlstudio.check) of a usda whose sublayer lies outside its folder, or is
    a FIFO, says so in one line and reads neither."""
    import mtlstudio

    (tmp_path / "secret.usda").write_text('#usda 1.0\ndef "Secret" {}\n')
    inner = tmp_path / "in"
    inner.mkdir()
    os.mkfifo(inner / "pipe.usda")
    (inner / "out.usda").write_text("#usda 1.0\n(\n    subLayers = [@../secret.usda@]\n)\n")
    (inner / "fifo.usda").write_text("#usda 1.0\n(\n    subLayers = [@pipe.usda@]\n)\n")
    assert main(["check", str(inner / "out.usda")]) == 1
    assert "outside its folder; not read (--allow-outside reads it) [outside]" in capsys.readouterr().out
    assert main(["check", str(inner / "fifo.usda")]) == 1  # (returns: nothing waits on the FIFO)
    assert "which is not a regular file; not read [outside]" in capsys.readouterr().out
    found = mtlstudio.check(str(inner / "out.usda"))
    assert [d.code for d in found] == ["outside"]
    found = mtlstudio.check(str(inner / "out.usda"), allow_outside=True)
    assert "outside" not in [d.code for d in found]


def test_a_usdz_layer_naming_an_absolute_path_composes_nothing_outside(tmp_path, capsys):
    """U1: a usdz whose root layer sublayers an absolute path outside the folder: render, convert
    and check refuse it (the containment check used to skip a package's own layers)."""
    from pxr import Sdf

    secret = tmp_path / "secret.usda"
    secret.write_text('#usda 1.0\ndef Material "SecretMat" {}\n')
    root = tmp_path / "root.usda"
    root.write_text(f"#usda 1.0\n(\n    subLayers = [@{secret}@]\n)\n")
    (tmp_path / "in").mkdir()
    usdz = str(tmp_path / "in" / "x.usdz")
    w = Sdf.ZipFileWriter.CreateNew(usdz)
    w.AddFile(str(root), "root.usda")
    w.Save()
    said = f"it pulls in {secret}, outside its folder; not read (--allow-outside reads it)"
    assert main(["render", usdz, "-m", "SecretMat", "-o", str(tmp_path / "x.png")]) == 1
    assert said in capsys.readouterr().err
    assert main(["convert", usdz, "-o", str(tmp_path / "o")]) == 1
    assert said in capsys.readouterr().err and not (tmp_path / "o" / "x.mtl").exists()
    assert main(["check", usdz]) == 1
    assert said in capsys.readouterr().out


def test_usd_cores_own_warnings_are_one_line_of_ours(tmp_path):
    """U15: usd-core's C++ diagnostics (function, line, build path) do not reach the terminal; what
    it said about a file is one warning of ours."""
    src = tmp_path / "w.usda"
    # (a relationship target usd-core warns about as it composes: a path that is not a prim's)
    src.write_text('#usda 1.0\ndef Material "M" (\n    references = @missing_layer.usda@\n)\n{\n}\n')
    r = _cli("convert", str(src), "-o", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert " at line " not in r.stderr and ".cpp" not in r.stderr and "/opt/" not in r.stderr, r.stderr
    assert "warning: usd-core: " in r.stderr, r.stderr


@pytest.mark.parametrize("clips", ["asset[] assetPaths = [@../outside_clip.usda@]\n            double2[] active = [(0, 0)]",
                                   'string templateAssetPath = "../c.#.usda"\n            double templateStartTime = 0\n'
                                   "            double templateEndTime = 1\n            double templateStride = 1"])
def test_value_clips_outside_the_folder_are_not_read(tmp_path, capsys, clips):
    """One rule for all: a layer's value clips (asset paths, or a template's folder), which usd-core
    opens as values are read, are checked against the input's folder like every other layer."""
    (tmp_path / "outside_clip.usda").write_text('#usda 1.0\ndef Xform "W" {}\n')
    (tmp_path / "in").mkdir()
    src = tmp_path / "in" / "a.usda"
    src.write_text(f"""#usda 1.0
def Xform "W" (
    clips = {{
        dictionary default = {{
            {clips}
            string primPath = "/W"
        }}
    }}
)
{{
}}
""")
    assert main(["check", str(src)]) == 1
    assert "outside its folder; not read (--allow-outside reads it) [outside]" in capsys.readouterr().out
    assert main(["convert", str(src), "-o", str(tmp_path / "o")]) == 1
    assert "outside its folder" in capsys.readouterr().err
