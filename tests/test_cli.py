"""The CLI contract: check / dump / set, exit codes, output format, atomic writes, no tracebacks."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from helpers import STUDIO, corpus_params
from mtlstudio.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def lib(tmp_path):
    p = tmp_path / "lib.mtl"
    p.write_bytes(b"# lib\nnewmtl red\nKd 1 0 0  # red\nNs 10\n\nnewmtl blue\nKd 0 0 1\n")
    return p


# -- check ---------------------------------------------------------------------
def test_check_clean_file(capsys):
    code, out, err = run(capsys, "check", STUDIO)
    assert (code, out) == (0, "")


def test_check_reports_errors(capsys, tmp_path):
    p = tmp_path / "bad.mtl"
    p.write_bytes(b"newmtl a\nKd 1 1\nfoo 1\n")
    code, out, _ = run(capsys, "check", str(p))
    assert code == 1
    assert out.splitlines() == [
        f"{p}:2:4: error: Kd expects 1 or 3 numbers, got 2 [arity]",
        f"{p}:3:1: warning: unknown statement 'foo' (kept as it is) [unknown-statement]",
    ]


def test_check_warnings_only_exit_0_and_strict_exit_1(capsys, tmp_path):
    p = tmp_path / "w.mtl"
    p.write_bytes(b"newmtl a\nfoo 1\n")
    assert run(capsys, "check", str(p))[0] == 0
    code, out, _ = run(capsys, "check", "--strict", str(p))
    assert code == 1 and ": error: unknown statement" in out


def test_check_many_files_and_missing_file(capsys, lib, tmp_path):
    code, out, _ = run(capsys, "check", str(lib), str(tmp_path / "nope.mtl"))
    assert code == 1
    assert out.startswith(f"{tmp_path / 'nope.mtl'}:1:1: error: cannot read the file")


def test_usage_errors_exit_2(capsys):
    assert run(capsys, "check")[0] == 2
    assert run(capsys, "frobnicate")[0] == 2
    assert run(capsys)[0] == 2
    assert run(capsys, "set", "only-a-file")[0] == 2


@pytest.mark.parametrize("path", corpus_params())
def test_check_corpus_has_no_errors(capsys, path):
    code, out, _ = run(capsys, "check", path)
    assert code == 0, out


# -- dump ------------------------------------------------------------------------
def test_dump_contract(capsys, tmp_path):
    p = tmp_path / "d.mtl"
    p.write_bytes(b"newmtl a\nKd 0.5\nNs 64\nTr 0.25\nillum 2\nmap_Kd -s 2 -o 0.1 0.2 -clamp on -blendu off t.png\n"
                  b"map_Bump -bm 0.5 -mm 0.1 0.9 -imfchan r h.png\nKq 1\n")
    code, out, _ = run(capsys, "dump", str(p))
    j = json.loads(out)
    assert code == 0
    m = j["materials"][0]
    assert m["name"] == "a" and m["line"] == 1
    assert m["Kd"] == [0.5, 0.5, 0.5] and m["Ns"] == 64 and m["illum"] == 2 and isinstance(m["illum"], int)
    assert m["d"] == 0.75 and m["Tr"] == 0.25
    assert m["maps"]["map_Kd"] == {"path": "t.png", "options": {"s": [2.0, 1.0, 1.0], "o": [0.1, 0.2, 0.0],
                                                                "clamp": True, "blendu": False}}
    assert m["maps"]["bump"] == {"path": "h.png", "options": {"bm": 0.5, "mm": [0.1, 0.9], "imfchan": "r"}}
    codes = {d["code"] for d in j["diagnostics"]}
    assert codes == {"unknown-statement", "texture-missing"}
    assert set(j["diagnostics"][0]) == {"line", "col", "severity", "code", "message"}


def test_dump_exit_1_on_errors_still_prints(capsys, tmp_path):
    p = tmp_path / "e.mtl"
    p.write_bytes(b"newmtl a\nKd nan\n")
    code, out, _ = run(capsys, "dump", str(p))
    assert code == 1
    assert json.loads(out)["diagnostics"][0]["code"] == "non-finite"


def test_dump_latin1_name(capsys, tmp_path):
    p = tmp_path / "l.mtl"
    p.write_bytes(b"newmtl Terraind\xe6k\n")
    code, out, _ = run(capsys, "dump", str(p))
    assert json.loads(out)["materials"][0]["name"] == "Terraind\u00e6k"


# -- set ---------------------------------------------------------------------------
def test_set_in_place_minimal_diff(capsys, lib):
    before = lib.read_bytes()
    code, out, err = run(capsys, "set", str(lib), "red", "Kd", "0.5", "0.25", "1")
    assert code == 0, err
    assert lib.read_bytes() == before.replace(b"Kd 1 0 0  # red", b"Kd 0.5 0.25 1  # red")


def test_set_adds_a_statement(capsys, lib):
    before = lib.read_bytes()
    assert run(capsys, "set", str(lib), "red", "Ks", "1")[0] == 0
    assert lib.read_bytes() == before.replace(b"Ns 10\n", b"Ns 10\nKs 1\n")  # the form as given


def test_set_numbers_shortest_form(capsys, lib):
    assert run(capsys, "set", str(lib), "red", "ns", "64.000")[0] == 0
    assert b"\nNs 64\n" in lib.read_bytes()
    assert run(capsys, "set", str(lib), "red", "Ns", "1e-1")[0] == 0
    assert b"\nNs 0.1\n" in lib.read_bytes()


def test_set_map_with_options_and_output_file(capsys, lib, tmp_path):
    before = lib.read_bytes()
    out = tmp_path / "out.mtl"
    code, _, err = run(capsys, "set", str(lib), "blue", "map_Kd", "-s", "2", "2", "-o", "0.5", "wood grain.png",
                       "-o", str(out))
    assert code == 0, err
    assert lib.read_bytes() == before
    assert out.read_bytes() == before + b"map_Kd -s 2 2 -o 0.5 wood grain.png\n"


def test_set_negative_numbers_are_values(capsys, lib):
    assert run(capsys, "set", str(lib), "red", "Kd", "-0.5", "0", "0")[0] == 0
    assert b"Kd -0.5 0 0  # red" in lib.read_bytes()


def test_set_rename(capsys, lib):
    assert run(capsys, "set", str(lib), "red", "newmtl", "deep", "red")[0] == 0
    assert b"newmtl deep red\n" in lib.read_bytes()


@pytest.mark.parametrize("argv, message", [
    (["nosuch", "Kd", "1"], "no material named 'nosuch'"),
    (["red", "Kd", "abc"], "expected a number, found 'abc'"),
    (["red", "Kd", "1", "2"], "Kd expects 1 or 3 numbers, got 2"),
    (["red", "Ns"], "Ns expects 1 number, got 0"),
    (["red", "Ns", "inf"], "not a finite number"),
    (["red", "Kq", "1"], "unknown statement 'Kq'"),
    (["red", "map_Kd", "-s"], "option -s expects"),
])
def test_set_refusals_leave_the_file_untouched(capsys, lib, argv, message):
    before = lib.read_bytes()
    mtime = os.stat(lib).st_mtime_ns
    code, out, err = run(capsys, "set", str(lib), *argv)
    assert code == 1
    assert message in err and "Traceback" not in err
    assert lib.read_bytes() == before and os.stat(lib).st_mtime_ns == mtime
    assert os.listdir(lib.parent) == ["lib.mtl"]  # no temp file left behind


def test_set_keeps_file_mode(capsys, lib):
    os.chmod(lib, 0o640)
    assert run(capsys, "set", str(lib), "red", "Ns", "2")[0] == 0
    assert os.stat(lib).st_mode & 0o777 == 0o640


def test_set_missing_file(capsys, tmp_path):
    code, _, err = run(capsys, "set", str(tmp_path / "x.mtl"), "a", "Kd", "1")
    assert code == 1 and "cannot read" in err


# -- the real console script ------------------------------------------------------
def _exe():
    exe = shutil.which("mtlstudio", path=os.path.dirname(sys.executable))
    return [exe] if exe else [sys.executable, "-m", "mtlstudio"]


def test_console_script_runs(tmp_path):
    p = tmp_path / "x.mtl"
    p.write_bytes(b"newmtl a\nKd 1\n")
    r = subprocess.run(_exe() + ["dump", str(p)], capture_output=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["materials"][0]["Kd"] == [1.0, 1.0, 1.0]


@settings(max_examples=40, deadline=None)
@given(hs.binary(max_size=300))
def test_no_input_gives_a_traceback(tmp_path_factory, data):
    p = tmp_path_factory.mktemp("fuzz") / "f.mtl"
    p.write_bytes(data)
    for argv in (["check", str(p)], ["dump", str(p)], ["set", str(p), "a", "Kd", "1"]):
        code = main(argv)
        assert code in (0, 1)


def test_check_and_dump_start_without_numpy():
    """The everyday commands stay quick to start: they import neither numpy nor USD."""
    code = ("import sys; from mtlstudio.cli import main\n"
            f"for argv in (['check', {STUDIO!r}], ['dump', {STUDIO!r}]):\n"
            "    try:\n        main(argv)\n    except SystemExit:\n        pass\n"
            "assert 'numpy' not in sys.modules and 'pxr' not in sys.modules, sorted(sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


def test_a_short_convert_imports_only_what_it_needs(tmp_path):
    """Start-up of a short conversion (issue "batches at studio scale"): a material library needs no
    numpy, and no conversion imports the other commands, tempfile, shutil, logging or dask."""
    obj = tmp_path / "tri.obj"
    obj.write_text("mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n")
    (tmp_path / "lib.mtl").write_text("newmtl a\nKd 0.5 0.5 0.5\nNs 50\n")
    never = ["tempfile", "shutil", "logging", "dask", "decimal", "mtlstudio.cli.render", "mtlstudio.cli.edit",
             "mtlstudio.preview", "imgui_bundle", "moderngl", "OpenImageIO"]
    for src, allowed in ((tmp_path / "lib.mtl", []), (obj, ["numpy"])):
        code = ("import sys; from mtlstudio.cli import main\n"
                f"assert main(['convert', {str(src)!r}, '-o', {str(tmp_path / 'out')!r}, '--force']) == 0\n"
                f"bad = [m for m in {never + (['numpy'] if not allowed else [])!r} if m in sys.modules]\n"
                "assert not bad, bad\n")
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 0, r.stderr[-2000:]


_JSON_LEAF = hs.one_of(hs.floats(allow_nan=False, allow_infinity=False), hs.integers(-10**6, 10**6), hs.booleans(),
                       hs.text(max_size=12), hs.sampled_from([1e-5, 1e-7, -2.5e-10, 0.0001, 1e16, 5e-324, -0.0]))
_JSON = hs.recursive(_JSON_LEAF, lambda kids: hs.lists(kids, max_size=4) | hs.dictionaries(
    hs.sampled_from(["Kd", "Ns", "name", "maps", "s", "path"]), kids, max_size=4), max_leaves=20)


@given(_JSON)
@settings(max_examples=300, deadline=None)
def test_dump_json_text_is_exactly_what_json_writes(obj):
    """dump's JSON (orjson where it gives the same text) is json.dumps(indent=2) byte for byte."""
    from mtlstudio.mtl.dump import to_text

    assert to_text({"materials": [obj]}) == json.dumps({"materials": [obj]}, indent=2, ensure_ascii=False)


def test_set_keeps_an_unknown_texture_option_as_written(capsys, lib):
    """tinyobjloader's -colorspace: a warning when read, kept verbatim when set (the map is used)."""
    assert run(capsys, "set", str(lib), "red", "map_Kd", "-colorspace", "sRGB", "-s", "2", "2", "x.png")[0] == 0
    assert b"map_Kd -colorspace sRGB -s 2 2 x.png\n" in lib.read_bytes()


@pytest.mark.parametrize("name, value", [("MTLSTUDIO_MAX_FILE_MB", "abc"), ("MTLSTUDIO_MAX_FILE_MB", ""),
                                         ("MTLSTUDIO_MAX_FILE_MB", "nan"), ("MTLSTUDIO_MAX_FILE_MB", "inf"),
                                         ("MTLSTUDIO_MAX_FILE_MB", "1e99"), ("MTLSTUDIO_MAX_TEXTURE_PIXELS", "abc")])
def test_a_limit_in_the_environment_that_is_not_a_size_is_one_clear_error(tmp_path, name, value):
    """Not an error at import (the API stays importable), one line and exit 2 on the command line,
    a clear OSError where the API reads a file (hardening, E1)."""
    env = dict(os.environ, **{name: value})
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "check", STUDIO], capture_output=True, text=True, env=env)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"mtlstudio: error: {name} must be a number above 0 and at most " \
        f"{2 ** 30 if name.endswith('MB') else 2 ** 40}, got {value!r}"
    code = ("import mtlstudio\ntry:\n    mtlstudio.check(%r)\nexcept OSError as e:\n    print('refused:', e)\n"
            "else:\n    print('read')\n" % STUDIO)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-1000:]
    assert ("refused:" in r.stdout) == name.endswith("MB")  # (pixels: only where a texture is decoded)


@pytest.mark.parametrize("value", ["abc", "0", "-1", "nan", "inf", "1e99"])
def test_a_bad_max_file_mb_is_a_usage_error_without_the_usage_of_set(value, capsys):
    assert main(["--max-file-mb", value, "check", STUDIO]) == 2
    err = capsys.readouterr().err
    assert "--max-file-mb needs a size in MB" in err and "mtlstudio set" not in err


def test_a_folder_where_a_file_is_expected_says_so(tmp_path, capsys):
    """--mesh FOLDER said 'Is a directory: 3' and edit FOLDER 'no such file' (hardening, F5)."""
    assert main(["render", STUDIO, "-o", str(tmp_path / "x.png"), "--mesh", str(tmp_path)]) == 1
    assert f"--mesh {tmp_path}: a folder, not a file" in capsys.readouterr().err
    assert main(["check", str(tmp_path)]) == 1
    assert f"{tmp_path}:1:1: error: cannot read the file: a folder, not a file [io-error]" in capsys.readouterr().out
    assert main(["edit", str(tmp_path)]) == 1
    assert "a folder, not a library or an OBJ" in capsys.readouterr().err


def test_out_of_memory_is_one_clear_line(tmp_path):
    """Hardening O6: running out of memory in check printed "MemoryError:"; now one plain line, exit 1
    (the process's address space is limited so that reading a 300 MB library cannot fit)."""
    big = tmp_path / "big.mtl"
    with open(big, "wb") as f:
        f.write(b"newmtl a\n" + b"Kd 1 1 1\n" * (300 * 2 ** 20 // 9))
    code = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (900 * 2 ** 20, 900 * 2 ** 20)); "
            "from mtlstudio.cli import main; sys.exit(main(['check', sys.argv[1]]))")
    r = subprocess.run([sys.executable, "-c", code, str(big)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stderr[-2000:]
    assert "out of memory" in r.stderr and "Traceback" not in r.stderr and "MemoryError" not in r.stderr
