"""The editor's file browser and textures outside the library's folder (issue 25, items 2 and 6),
without a window: the listing, the path checks, the copy and the remembered switch."""

from __future__ import annotations

import os
import shutil

import pytest

from helpers import SAMPLES, STUDIO
from mtlstudio import kinds
from mtlstudio.app import browser, outside
from mtlstudio.app.state import AppState


@pytest.fixture
def lib(tmp_path):
    """A library in ``lib/`` and an image in a sibling folder ``other/``."""
    (tmp_path / "lib").mkdir()
    shutil.copyfile(STUDIO, tmp_path / "lib" / "studio.mtl")
    shutil.copytree(os.path.join(SAMPLES, "textures"), tmp_path / "lib" / "textures")
    (tmp_path / "other").mkdir()
    shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "other" / "wood.png")
    return tmp_path / "lib" / "studio.mtl"


def test_the_listing_shows_folders_then_files_of_the_kinds_asked(tmp_path):
    for name in ("b.mtl", "a.obj", "c.png", "notes.txt", ".hidden.mtl"):
        (tmp_path / name).write_bytes(b"")
    (tmp_path / "sub").mkdir()
    (tmp_path / ".git").mkdir()
    ls = browser.listing(str(tmp_path), kinds.ACCEPTS["edit"])
    assert ls.folders == ("sub",) and ls.files == ("a.obj", "b.mtl") and not ls.error
    assert browser.listing(str(tmp_path), (kinds.IMAGE,)).files == ("c.png",)
    assert browser.listing(str(tmp_path)).files == ("a.obj", "b.mtl", "c.png", "notes.txt")
    assert browser.listing(str(tmp_path / "nope")).error


def test_a_huge_folder_is_listed_in_part(tmp_path, monkeypatch):
    monkeypatch.setattr(browser, "MAX_ENTRIES", 5)
    for i in range(8):
        (tmp_path / f"m{i}.mtl").write_bytes(b"")
    ls = browser.listing(str(tmp_path), (kinds.MTL,))
    assert ls.cut and len(ls.files) == 5


def test_the_path_checks_say_why(tmp_path):
    (tmp_path / "lib.mtl").write_bytes(b"")
    f, missing = str(tmp_path / "lib.mtl"), str(tmp_path / "typo.mtl")
    assert browser.problem(f, "file") == ""
    assert "does not exist" in browser.problem(missing, "file")  # (a mistyped Open: not a new library)
    assert "is a folder" in browser.problem(str(tmp_path), "file")
    assert browser.problem(missing, "new") == ""  # Save as a new name
    assert "does not exist" in browser.problem(str(tmp_path / "no" / "x.mtl"), "new")
    assert browser.problem(str(tmp_path / "thumbs"), "folder") == ""
    assert "is a file" in browser.problem(f, "folder")
    assert browser.problem("  ", "file")
    assert browser.folder_of(f) == str(tmp_path) and browser.folder_of(str(tmp_path)) == str(tmp_path)
    assert browser.folder_of(str(tmp_path / "no" / "deeper" / "x.mtl")) == str(tmp_path)


def test_leaves_and_names(lib, tmp_path):
    folder = str(lib.parent)
    assert not outside.leaves(folder, "textures/checker_diffuse.png")
    assert outside.leaves(folder, "../other/wood.png") and outside.leaves(folder, str(tmp_path / "other"))
    assert outside.name_for(folder, str(tmp_path / "other" / "wood.png")) == "../other/wood.png"


def test_copy_beside_reuses_the_same_bytes_and_never_overwrites_others(lib, tmp_path):
    folder, src = str(lib.parent), str(tmp_path / "other" / "wood.png")
    assert outside.copy_beside(folder, src) == "textures/wood.png"
    assert outside.copy_beside(folder, src) == "textures/wood.png"  # (the same bytes: that file)
    (tmp_path / "other" / "x").mkdir()
    other = tmp_path / "other" / "x" / "wood.png"
    other.write_bytes(b"other bytes")
    assert outside.copy_beside(folder, str(other)) == "textures/wood-2.png"
    assert (lib.parent / "textures" / "wood.png").read_bytes() == (tmp_path / "other" / "wood.png").read_bytes()
    assert (lib.parent / "textures" / "wood-2.png").read_bytes() == b"other bytes"


def test_an_image_outside_asks_and_copy_assigns_the_copy(lib, tmp_path):
    from mtlstudio.app.main import Editor
    from mtlstudio.app.prompts import OUTSIDE

    ed = Editor(AppState.open(str(lib)))
    assert ed.assign_texture("map_Kd", str(tmp_path / "other" / "wood.png"))
    assert ed.prompt.kind == OUTSIDE and ed.state.material.get("map_Kd") is None  # (asked, nothing set yet)
    ed.outside_copy()
    assert ed.prompt is None and ed.state.material.get("map_Kd").path == "textures/wood.png"
    assert not ed.state.read_outside


def test_read_outside_is_remembered_for_that_library(lib, tmp_path):
    from mtlstudio.app.main import Editor

    ed = Editor(AppState.open(str(lib)))
    ed.assign_texture("map_Kd", str(tmp_path / "other" / "wood.png"))
    ed.outside_read()
    assert ed.state.material.get("map_Kd").path == "../other/wood.png" and ed.state.read_outside
    assert not [d for d in ed.state.diagnostics() if d.code == "texture-outside"]
    assert AppState.open(str(lib)).read_outside  # (opened again: still reads outside)
    outside.switch(ed.state, False)
    assert not AppState.open(str(lib)).read_outside
    assert [d for d in ed.state.diagnostics() if d.code == "texture-outside"]


def test_a_library_with_maps_outside_says_so_and_copies_them_in_one_step(lib, tmp_path):
    from mtlstudio.app.main import Editor

    text = lib.read_text().replace("map_Kd -s 2 2 textures/checker_diffuse.png", "map_Kd -s 2 2 ../other/wood.png")
    assert text != lib.read_text()
    lib.write_text(text)
    ed = Editor(AppState.open(str(lib)))
    st = ed.state
    assert st.outside_said() and "outside the library's folder" in st.banner()
    undo_depth = len(st.library.undo)
    ed.copy_outside_maps()
    assert not st.outside_said() and st.banner() is None
    assert b"map_Kd -s 2 2 textures/wood.png\n" in st.library.doc.write()  # (options kept, only the name changed)
    assert len(st.library.undo) == undo_depth + 1  # one undo step for them all
    st.do_undo()
    assert st.outside_said()


def test_a_texture_inside_is_assigned_at_once(lib):
    from mtlstudio.app.main import Editor

    ed = Editor(AppState.open(str(lib)))
    assert ed.assign_texture("map_Ks", str(lib.parent / "textures" / "stripes_specular.png"))
    assert ed.prompt is None and ed.state.material.get("map_Ks").path == "textures/stripes_specular.png"


def test_the_ui_scale_is_remembered_and_kept_in_range():
    from mtlstudio.app import uiscale

    assert uiscale.saved() is None and uiscale.chosen(None) == uiscale.monitor_scale() == 1.0  # (no window)
    uiscale.remember(1.5)
    assert uiscale.saved() == 1.5
    assert uiscale.chosen(3.0) == 2.0 and uiscale.chosen(0.1) == 0.75
    uiscale.remember(None)
    assert uiscale.saved() is None


def test_buttons_wrap_and_texts_are_cut_with_an_ellipsis():
    """The layout helpers need ImGui's font measurements: a bare context without a window."""
    from imgui_bundle import imgui

    from mtlstudio.app import layout

    ctx = imgui.create_context()
    try:
        io = imgui.get_io()
        io.set_ini_filename(None)  # (a bare context writes no imgui.ini into the working folder)
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures  # (fonts made as text asks, no GL)
        io.display_size = imgui.ImVec2(800, 600)
        imgui.new_frame()
        wide = layout.button_lines(["add", "duplicate", "rename", "delete"], 1000.0)
        narrow = layout.button_lines(["add", "duplicate", "rename", "delete"], 150.0)
        assert wide == [["add", "duplicate", "rename", "delete"]] and len(narrow) >= 2
        assert [b for line in narrow for b in line] == ["add", "duplicate", "rename", "delete"]
        text = "2: Highlight on (ambient, diffuse and specular)"
        cut = layout.fitted(text, 120.0)
        assert cut.endswith("...") and imgui.calc_text_size(cut).x <= 120.0 and text.startswith(cut[:-3])
        assert layout.fitted("short", 500.0) == "short"
        imgui.end_frame()
    finally:
        imgui.destroy_context(ctx)


def test_a_character_no_font_covers_is_shown_as_its_code():
    from mtlstudio.app.fonts import shown

    def latin_only(code):
        return code < 0x250

    assert shown("caf\u00e9", latin_only) == "caf\u00e9"
    assert shown("\u05e2\u05e5 wood", latin_only) == "\\u05e2\\u05e5 wood"
    assert shown("x\U0001f600", latin_only) == "x\\U0001f600"
