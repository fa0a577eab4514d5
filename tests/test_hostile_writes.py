"""Nothing is damaged: edits and outputs write regular files only, through links to their targets,
keep owner and mode, refuse read-only files unless --force, and concurrent edits lose nothing."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import threading

import pytest

from mtlstudio.cli import main

LIB = b"newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n"


@pytest.fixture
def lib(tmp_path):
    p = tmp_path / "lib.mtl"
    p.write_bytes(LIB)
    return p


def test_set_with_an_empty_output_is_a_usage_error_and_edits_nothing(lib, capsys):
    assert main(["set", str(lib), "a", "Kd", "0", "0", "1", "-o", ""]) == 2
    assert lib.read_bytes() == LIB and "empty" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["set", "render"])
def test_a_fifo_as_output_is_refused_and_stays_a_fifo(lib, tmp_path, capsys, command):
    fifo = tmp_path / "out.png"
    os.mkfifo(fifo)
    argv = (["set", str(lib), "a", "Ns", "5", "-o", str(fifo)] if command == "set" else
            ["render", str(lib), "--size", "8", "--reference", "-o", str(fifo)])
    assert main(argv) == 1
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and "not a regular file" in capsys.readouterr().err


def test_set_on_a_fifo_input_does_not_hang(tmp_path, capsys):
    fifo = tmp_path / "lib.mtl"
    os.mkfifo(fifo)
    assert main(["set", str(fifo), "a", "Ns", "5"]) == 1
    assert "not a regular file" in capsys.readouterr().err


def test_set_on_a_symlink_edits_the_target_and_keeps_the_link(lib, tmp_path):
    link = tmp_path / "link.mtl"
    os.symlink(lib.name, link)
    assert main(["set", str(link), "a", "Ns", "5"]) == 0
    assert os.path.islink(link) and b"Ns 5" in lib.read_bytes()


def test_set_on_a_read_only_file_needs_force(lib, capsys):
    os.chmod(lib, 0o444)
    assert main(["set", str(lib), "a", "Ns", "5"]) == 1
    assert lib.read_bytes() == LIB and "read-only" in capsys.readouterr().err
    assert main(["set", "--force", str(lib), "a", "Ns", "5"]) == 0
    assert b"Ns 5" in lib.read_bytes() and stat.S_IMODE(os.stat(lib).st_mode) == 0o444


@pytest.mark.skipif(os.geteuid() != 0, reason="changing a file's owner needs root")
def test_root_editing_another_users_file_leaves_it_theirs(lib):
    os.chown(lib, 1234, 2345)
    os.chmod(lib, 0o640)
    assert main(["set", str(lib), "a", "Ns", "5"]) == 0
    st = os.stat(lib)
    assert (st.st_uid, st.st_gid, stat.S_IMODE(st.st_mode)) == (1234, 2345, 0o640)


def test_concurrent_sets_on_different_materials_lose_no_edit(lib):
    """Twenty pairs of set runs at once, each on its own material: every edit lands."""
    for k in range(20):
        procs = [subprocess.Popen([sys.executable, "-m", "mtlstudio", "set", str(lib), m, "Ns", str(k)])
                 for m in ("a", "b")]
        assert [p.wait() for p in procs] == [0, 0]
        text = lib.read_bytes().decode()
        assert text.count(f"Ns {k}\n") == 2, text


def test_concurrent_sets_in_threads_lose_no_edit(lib):
    errors = []

    def edit(m, k):
        errors.append(main(["set", str(lib), m, "Ni", str(1 + k / 10)]))

    threads = [threading.Thread(target=edit, args=(m, k)) for k in range(5) for m in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [0] * 10 and lib.read_bytes().decode().count("Ni ") == 2


# -- reads: regular files only, of a bounded size ---------------------------------------
def test_devices_and_fifos_are_not_read(tmp_path, capsys):
    fifo = tmp_path / "m.obj"
    os.mkfifo(fifo)
    (tmp_path / "z.obj").write_bytes(b"mtllib /dev/zero\nmtllib zero.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    os.symlink("/dev/zero", tmp_path / "zero.mtl")
    for argv in (["check", "/dev/zero"], ["thumbs", str(fifo), "-o", str(tmp_path / "t"), "--jobs", "1"],
                 ["convert", str(fifo), "-o", str(tmp_path / "u"), "--jobs", "1"]):
        assert main(argv) == 1
        said = capsys.readouterr()
        assert "not a regular file" in said.out + said.err, (argv, said)
    assert main(["convert", str(tmp_path / "z.obj"), "-o", str(tmp_path / "u2"), "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    assert "mtllib '/dev/zero'" in err and "mtllib 'zero.mtl'" in err  # outside / not a regular file: not read


def test_a_file_over_the_size_limit_is_refused_with_the_way_to_raise_it(tmp_path):
    p = tmp_path / "big.mtl"
    p.write_bytes(b"newmtl a\nKd 1 0 0\n" * 40000)  # 720 KB
    env = dict(os.environ, MTLSTUDIO_MAX_FILE_MB="0.5")
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "check", str(p)], env=env, capture_output=True, text=True)
    assert r.returncode == 1 and "MTLSTUDIO_MAX_FILE_MB" in r.stdout + r.stderr
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "check", str(p)], capture_output=True, text=True)
    assert r.returncode == 0
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "--max-file-mb", "0.5", "check", str(p)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "over the 0.5 MB limit" in r.stdout + r.stderr, r.stdout + r.stderr
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "--max-file-mb=2", "check", str(p)], env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_letter_case_fallback_does_not_list_a_linked_folder_outside(tmp_path, monkeypatch):
    from mtlstudio.mtl.resolver import FileResolver

    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "Private.png").write_bytes(b"x")
    (tmp_path / "lib").mkdir()
    os.symlink(tmp_path / "secret", tmp_path / "lib" / "tex")
    listed = []
    real_listdir = os.listdir
    monkeypatch.setattr(os, "listdir", lambda p: listed.append(os.path.realpath(p)) or real_listdir(p))
    r = FileResolver(str(tmp_path / "lib")).resolve("TEX/private.png")
    assert not r.found and str(tmp_path / "secret") not in listed
    assert FileResolver(str(tmp_path / "lib"), allow_outside=True).resolve("tex/private.png").found


# -- USD -> MTL composes only what lies inside, and writes only whole statements --------
def test_usd_sublayers_and_references_outside_are_not_composed(tmp_path, capsys):
    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "private.usda").write_text(
        '#usda 1.0\ndef Material "Leak" (customData = {dictionary mtlstudio = {string mtl_name = "leak"}})\n{\n}\n')
    (tmp_path / "in").mkdir()
    for kind, text in (("sub", 'subLayers = [@../secret/private.usda@]'), ("ref", "")):
        body = '#usda 1.0\n(\n    %s\n)\n' % text
        if kind == "ref":
            body += 'def "X" (references = @../secret/private.usda@)\n{\n}\n'
        (tmp_path / "in" / f"{kind}.usda").write_text(body)
        assert main(["convert", str(tmp_path / "in" / f"{kind}.usda"), "-o", str(tmp_path / "out"), "--jobs", "1",
                     "--force"]) == 1
        err = capsys.readouterr().err
        assert "outside its folder" in err and "--allow-outside" in err, err
        assert not (tmp_path / "out" / f"{kind}.mtl").exists()
    assert main(["convert", str(tmp_path / "in" / "sub.usda"), "-o", str(tmp_path / "out"), "--jobs", "1",
                 "--allow-outside"]) == 0
    assert "newmtl leak" in (tmp_path / "out" / "sub.mtl").read_text()


def test_usd_sublayer_that_is_a_fifo_does_not_hang(tmp_path, capsys):
    os.mkfifo(tmp_path / "pipe.usda")
    (tmp_path / "a.usda").write_text('#usda 1.0\n(\n    subLayers = [@./pipe.usda@]\n)\n')
    assert main(["convert", str(tmp_path / "a.usda"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 1
    assert "not a regular file" in capsys.readouterr().err


def test_customdata_text_cannot_add_statements_to_the_mtl(tmp_path, capsys):
    (tmp_path / "evil.usda").write_text(
        '#usda 1.0\ndef Material "M" (customData = {dictionary mtlstudio = {\n'
        '    string mtl_name = "m"\n    string map_Ks_missing = "x.png\\nKd 9 9 9"\n'
        '    string map_Ka = "tex\\\\"\n    string[] unknown = ["foo 1\\rKd 8 8 8", "newmtl other"]\n}})\n{\n}\n')
    assert main(["convert", str(tmp_path / "evil.usda"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 0
    text = (tmp_path / "out" / "evil.mtl").read_text()
    assert "Kd" not in text and "other" not in text and text.count("newmtl") == 1, text
    err = capsys.readouterr().err
    assert err.count("not written") == 4, err


def test_a_texture_over_the_pixel_limit_is_a_clear_warning_not_gigabytes(tmp_path):
    import shutil

    from helpers import SAMPLES

    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "big.png")
    (tmp_path / "m.mtl").write_bytes(b"newmtl m\nKd 1 1 1\nmap_Kd big.png\n")
    env = dict(os.environ, MTLSTUDIO_MAX_TEXTURE_PIXELS="100")
    r = subprocess.run([sys.executable, "-m", "mtlstudio", "render", str(tmp_path / "m.mtl"), "--size", "16",
                        "-o", str(tmp_path / "x.png")], env=env, capture_output=True, text=True)
    assert r.returncode == 0 and "over the texture limit" in r.stderr and "MTLSTUDIO_MAX_TEXTURE_PIXELS" in r.stderr
    assert "Traceback" not in r.stderr and (tmp_path / "x.png").is_file()


def test_an_empty_texture_in_a_usdz_is_a_warning(tmp_path, capsys):
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "z.mtl").write_bytes(b"newmtl a\nKd 1 1 1\nmap_Kd empty.png\n")
    assert main(["convert", str(tmp_path / "z.mtl"), "-o", str(tmp_path / "out"), "--format", "usdz",
                 "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    assert "map_Kd 'empty.png': an empty file; not connected" in err and "SdfZipFileWriter" not in err


def test_usd_errors_are_one_line_without_cpp_internals(tmp_path, capsys):
    (tmp_path / "bad.usda").write_text('#usda 1.0\ndef Material "M" {\n  garbage here\n')
    assert main(["convert", str(tmp_path / "bad.usda"), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 1
    assert main(["check", str(tmp_path / "bad.usda")]) == 1
    said = capsys.readouterr()
    for text in (said.err, said.out):
        assert "bad.usda:4:1: Expected }" in text and "pxrInternal" not in text and ".cpp" not in text, text


def test_a_broken_png_texture_is_one_clear_warning_without_libpng_noise(tmp_path):
    (tmp_path / "trunc.png").write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x10")
    (tmp_path / "t.mtl").write_bytes(b"newmtl a\nKd 1 1 1\nmap_Kd trunc.png\n")
    for argv in (["render", str(tmp_path / "t.mtl"), "--size", "16", "-o", str(tmp_path / "x.png")],
                 ["thumbs", str(tmp_path / "t.mtl"), "-o", str(tmp_path / "th"), "--size", "16", "--jobs", "1"]):
        r = subprocess.run([sys.executable, "-m", "mtlstudio", *argv], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "libpng" not in r.stderr and "map_Kd 'trunc.png': unreadable (a broken PNG file" in r.stderr


def test_the_temporary_file_is_new_private_and_never_a_link(tmp_path, monkeypatch):
    """atomic_output's temporary (made without tempfile): a name of its own each time, mode 0600
    until the end, and a link planted under the name it would pick is never followed."""
    from mtlstudio import fileio

    out = tmp_path / "x.usda"
    seen = set()
    for _ in range(20):
        with fileio.atomic_output(str(out)) as tmp:
            assert os.path.basename(tmp).startswith(".x.usda.") and tmp.endswith(".usda")
            assert os.stat(tmp).st_mode & 0o777 == 0o600 and os.path.getsize(tmp) == 0
            seen.add(tmp)
            with open(tmp, "w") as f:
                f.write("ok")
    assert len(seen) == 20 and out.read_text() == "ok" and os.listdir(tmp_path) == ["x.usda"]
    victim = tmp_path / "victim"
    victim.write_text("keep")
    names = iter([b"\x01" * 6, b"\x02" * 6])
    planted = tmp_path / (".x.usda." + (b"\x01" * 6).hex() + ".usda")
    os.symlink(victim, planted)
    monkeypatch.setattr(os, "urandom", lambda n: next(names))
    with fileio.atomic_output(str(out)) as tmp:
        assert tmp.endswith((b"\x02" * 6).hex() + ".usda")  # (the planted name was skipped)
    assert victim.read_text() == "keep"


def test_leftovers_of_stopped_writes_go_and_nothing_else(tmp_path, monkeypatch):
    """remove_leftovers (after Ctrl-C or a killed worker): the temporary files and staging folders
    of the given outputs go, names with dots included; another file's temporary, the user's own
    dot files and the outputs themselves stay.  One listing per folder, whatever the batch size."""
    from mtlstudio import fileio

    (tmp_path / "a.b.png").write_text("done")
    for left in [".a.b.png.0123abcd.png", ".m1.png.ff.png", ".x.usdz.staging-9"]:
        (tmp_path / left).mkdir() if "staging" in left else (tmp_path / left).write_text("half")
    keep = [".bashrc", ".m10.png.aa.png", ".other.png.12.png", "a.b.png"]
    for k in keep[:-1]:
        (tmp_path / k).write_text("mine")
    listed = []
    real = os.listdir
    monkeypatch.setattr(os, "listdir", lambda p: listed.append(p) or real(p))
    fileio.remove_leftovers([str(tmp_path / n) for n in ["a.b.png", "m1.png", "x.usdz", "m2.png"] * 500])
    monkeypatch.undo()
    assert sorted(os.listdir(tmp_path)) == sorted(keep) and len(listed) == 1


def test_folder_inputs_do_not_follow_links_out_or_round(tmp_path, capsys):
    """Hardening F1 / F2: two links to "." (a loop) and a linked sub-folder and file leading out of
    the folder: convert DIR and thumbs DIR finish, each real library once, nothing outside read."""
    import time

    from mtlstudio.cli import main

    lib = tmp_path / "lib"
    (lib / "sub").mkdir(parents=True)
    outside = tmp_path / "outside"
    outside.mkdir()
    (lib / "a.mtl").write_text("newmtl a\nKd 1 0 0\n")
    (lib / "sub" / "b.mtl").write_text("newmtl b\nKd 0 1 0\n")
    (outside / "secret.mtl").write_text("newmtl secret\nKd 0 0 1\n")
    os.symlink(".", lib / "loop1")
    os.symlink("..", lib / "sub" / "loop2")
    os.symlink(str(outside), lib / "away")
    os.symlink(str(outside / "secret.mtl"), lib / "linked_secret.mtl")
    os.symlink("a.mtl", lib / "again.mtl")  # (a second name of a file of the tree: one input)
    t = time.perf_counter()
    assert main(["convert", str(lib), "-o", str(tmp_path / "usd")]) == 0
    capsys.readouterr()
    assert time.perf_counter() - t < 30
    assert sorted(p.name for p in (tmp_path / "usd").iterdir()) == ["a.usda", "b.usda"]
    assert main(["thumbs", str(lib), "-o", str(tmp_path / "th"), "--size", "16", "--jobs", "1"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in (tmp_path / "th").iterdir()) == ["a", "b"]


def test_a_long_name_in_any_script_makes_a_file_name_that_fits(tmp_path, capsys):
    """Hardening F3: 100 CJK characters are 300 UTF-8 bytes; the thumbnail's name is cut to fit
    the 255-byte limit of file names, and the batch writes it."""
    from mtlstudio.cli import main
    from mtlstudio.fileio import safe_name

    name = "漢" * 100
    assert len(safe_name(name).encode("utf-8")) <= 180
    (tmp_path / "cjk.mtl").write_text(f"newmtl {name}\nKd 1 0 0\n", encoding="utf-8")
    assert main(["thumbs", str(tmp_path / "cjk.mtl"), "-o", str(tmp_path / "out"), "--size", "16"]) == 0
    (written,) = (tmp_path / "out" / "cjk").iterdir()
    assert len(written.name.encode("utf-8")) <= 255 and written.name.startswith("漢")
    assert main(["convert", str(tmp_path / "cjk.mtl"), "-o", str(tmp_path / "usd")]) == 0


def test_texture_copies_follow_the_rules_of_every_output(tmp_path, capsys):
    """Hardening T2 / T4: --textures copy never replaces an existing file without --force, never
    writes through a link planted in the textures folder or into a FIFO, and copies only regular
    files within the size limit (a sparse 600 MB texture is not copied whole)."""
    from mtlstudio.cli import main

    src = tmp_path / "src"
    src.mkdir()
    from helpers import SAMPLES

    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), src / "wood.png")
    with open(src / "huge.png", "wb") as f:
        f.truncate(600 * 2 ** 20)  # (sparse: no disk used)
    (src / "m.mtl").write_text("newmtl a\nmap_Kd wood.png\nnewmtl b\nmap_Ke huge.png\n")
    out = tmp_path / "out"
    tex = out / "m_textures"
    tex.mkdir(parents=True)
    (tex / "wood.png").write_bytes(b"mine")
    outside = tmp_path / "precious.png"
    outside.write_bytes(b"precious")
    os.symlink(str(outside), tex / "huge.png")
    main(["convert", str(src / "m.mtl"), "-o", str(out), "--textures", "copy"])
    err = capsys.readouterr().err
    assert (tex / "wood.png").read_bytes() == b"mine" and "exists in the textures folder" in err
    assert outside.read_bytes() == b"precious" and os.path.islink(tex / "huge.png")
    assert "over the" in err or "symbolic link" in err
    # with --force the existing copy is replaced; the link still is not written through
    (out / "m.usda").unlink()
    assert main(["convert", str(src / "m.mtl"), "-o", str(out), "--textures", "copy", "--force"]) == 0
    capsys.readouterr()
    assert (tex / "wood.png").read_bytes() == (src / "wood.png").read_bytes()
    assert outside.read_bytes() == b"precious"
    os.unlink(tex / "wood.png")
    os.mkfifo(tex / "wood.png")
    (out / "m.usda").unlink()
    main(["convert", str(src / "m.mtl"), "-o", str(out), "--textures", "copy", "--force"])
    assert "not a regular file" in capsys.readouterr().err


def test_a_texture_copy_takes_its_name_only_if_still_free(tmp_path):
    """T5: two conversions into one folder, one stem: the name a copy takes must be free when the
    copy is done (another process may have taken it since it looked): the second is refused, and
    the first one's texture stays what it was -- never one asset's material with the other's image."""
    import os

    from mtlstudio.usd.staging import copy_file

    src = tmp_path / "mine.png"
    src.write_bytes(b"mine")
    dst = tmp_path / "out" / "a_textures" / "tex.png"
    dst.parent.mkdir(parents=True)
    dst.write_bytes(b"theirs")  # (written by the other conversion after this one looked)
    with pytest.raises(FileExistsError, match="written meanwhile by another process"):
        copy_file(str(src), str(dst), exclusive=True)
    assert dst.read_bytes() == b"theirs" and os.listdir(dst.parent) == ["tex.png"]  # (no temporary left)
    copy_file(str(src), str(dst))  # (--force: replaced)
    assert dst.read_bytes() == b"mine"
