"""Copy and paste between materials (issue 25 wishlist), without a window: MTL text on the
clipboard, a whole material, a group of settings, one statement, lines from a text editor; one
undo step each."""

from __future__ import annotations

import shutil

import pytest

from helpers import STUDIO
from mtlstudio.app import clipboard as cb
from mtlstudio.app.main import Editor
from mtlstudio.app.state import AppState


@pytest.fixture
def ed(tmp_path):
    shutil.copyfile(STUDIO, tmp_path / "studio.mtl")
    return Editor(AppState.open(str(tmp_path / "studio.mtl")))


def select(ed, name):
    ed.state.selected = next(i for i, m in enumerate(ed.state.materials) if m.name == name)
    return ed.state.material


def test_a_copied_material_is_mtl_text(ed):
    mat = select(ed, "checker_wood")
    ed.cmd_copy()
    text = ed.clip.text()
    assert text.startswith("newmtl checker_wood\n") and "map_Kd -s 2 2 textures/checker_diffuse.png\n" in text
    assert cb.from_text(text, ed.clip) is ed.clip
    assert [k for k, _ in ed.clip.entries] == [ln.key for ln in mat.lines if ln.key and ln.key != "newmtl"]


def test_pasting_a_material_makes_the_target_say_the_same_in_one_undo_step(ed):
    src = select(ed, "checker_wood")
    ed.cmd_copy()
    before = ed.state.library.doc.write()
    dst = select(ed, "glossy_plastic")
    depth = len(ed.state.library.undo)
    ed.cmd_paste()
    assert dst.name == "glossy_plastic"  # (its name stays)
    assert {ln.key: ln.text for ln in dst.lines if ln.key and ln.key != "newmtl"} == \
        {ln.key: ln.text for ln in src.lines if ln.key and ln.key != "newmtl"}
    assert len(ed.state.library.undo) == depth + 1
    ed.state.do_undo()
    assert ed.state.library.doc.write() == before


def test_a_group_paste_replaces_that_group_only(ed):
    src = select(ed, "glossy_plastic")
    ed.put_clip(cb.copy(src, "colour"))
    assert {k for k, _ in ed.clip.entries} <= {"Ka", "Kd", "Ks", "Ke", "Tf"}
    dst = select(ed, "brushed_metal")
    ns_before, illum_before = dst.get("Ns"), dst.get("illum")
    cb.paste(ed.state, ed.clip)
    for key in ("Ka", "Kd", "Ks", "Ke", "Tf"):
        assert (dst.get(key) is None) == (src.get(key) is None) and (dst.get(key) is None or
                                                                     dst.find_line(key).text == src.find_line(key).text)
    assert dst.get("Ns") == ns_before and dst.get("illum") == illum_before


def test_one_statement_and_lines_from_a_text_editor_paste(ed):
    dst = select(ed, "matte_clay")
    clip = cb.from_text("Kd 0.1 0.2 0.3\n", None)
    assert clip.what == "Kd"
    cb.paste(ed.state, clip)
    assert dst.find_line("Kd").text == "0.1 0.2 0.3"
    clip = cb.from_text("Ns 250\nKs 0.5 0.5 0.5   # shiny\n", None)
    assert clip.what == "lines"
    ka = dst.get("Ka")
    cb.paste(ed.state, clip)
    assert dst.get("Ns") == 250 and dst.get("Ka") == ka  # (lines set what they say, remove nothing)
    assert cb.from_text("just some words", None) is None and cb.from_text("", None) is None


def test_paste_as_a_new_material(ed):
    select(ed, "checker_wood")
    ed.cmd_copy()
    n = len(ed.state.materials)
    ed.cmd_paste_new()
    ed.cmd_paste_new()
    names = [m.name for m in ed.state.materials]
    assert len(names) == n + 2 and "checker_wood copy" in names and "checker_wood copy 2" in names
    assert ed.state.material.name == "checker_wood copy 2" and ed.state.material.get("map_Kd") is not None


def test_values_are_pasted_as_written(ed):
    dst = select(ed, "matte_clay")
    cb.paste(ed.state, cb.from_text("newmtl x\nKd 0.800000 0.450000 0.300000\n", None))
    assert dst.find_line("Kd").text == "0.800000 0.450000 0.300000"
