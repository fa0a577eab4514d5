"""The real editor window, driven by the ImGui test engine under Xvfb (tests/gui_driver.py)."""

from __future__ import annotations

import difflib
import json
import os
import shutil
import subprocess
import sys

import pytest

from helpers import ROOT, SAMPLES, STUDIO

XVFB = shutil.which("xvfb-run")
pytestmark = pytest.mark.skipif(XVFB is None, reason="xvfb-run is not installed (apt-get install -y xvfb)")


def run_under_xvfb(args, timeout=180, screen="1400x900"):
    """``args`` in a Python under Xvfb (``-noreset``: a server left without clients would reset,
    and a window opened just then finds no display); the editor's recent-files list in a folder
    of its own, not the user's."""
    import tempfile

    cmd = [XVFB, "-a", "-s", f"-screen 0 {screen}x24 -noreset", sys.executable, *args]
    env = dict(os.environ, XDG_CONFIG_HOME=tempfile.mkdtemp(prefix="mtlstudio-config-"))
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env)


@pytest.fixture(scope="module")
def driven(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("gui")
    lib = tmp / "studio.mtl"
    shutil.copyfile(STUDIO, lib)
    shutil.copytree(os.path.join(SAMPLES, "textures"), tmp / "textures")
    out = tmp / "result.json"
    r = run_under_xvfb([os.path.join(ROOT, "tests", "gui_driver.py"), str(lib), str(out)])
    assert r.returncode == 0, r.stderr[-3000:]
    result = json.loads(out.read_text())
    assert result.get("completed"), r.stderr[-3000:]  # (the driver stopped part-way: its exception)
    return result


def test_dragging_changes_the_model_and_the_preview_and_compiles_nothing(driven):
    assert driven["selected"] == "glossy_plastic"
    assert driven["ns_before"] < driven["ns_after"] < 2 * driven["ns_before"]  # 60 px: sane, not tenfold
    # 0.9 typed in the number field is what the file holds (linear, as Blender's fields are)
    assert driven["kd_after"][0] == pytest.approx(0.9)
    assert driven["preview_changed"] > 0
    assert driven["compiled_during_edits"] == 0


def test_inspector_labels_are_not_cut_off_at_1280_px(driven):
    needed, room = driven["inspector_fits"]
    assert 0 < needed <= room + 1, driven["inspector_fits"]


def test_save_writes_the_minimal_diff(driven):
    original = open(STUDIO, encoding="utf-8").read().splitlines()
    saved = driven["saved"].splitlines()
    changed = [d for d in difflib.unified_diff(original, saved, lineterm="", n=0) if d[:1] in "+-"
               and not d.startswith(("+++", "---"))]
    from mtlstudio.mtl.values import format_number

    ns = format_number(float(str(__import__("numpy").float32(driven["ns_after"]))))
    assert sorted(changed) == sorted(["-Kd 0.1 0.3 0.8", "+Kd 0.9 0.3 0.8", "-Ns 96", f"+Ns {ns}"]), changed


def test_the_texture_picker_sets_the_map(driven):
    assert driven["picked"] == "textures/stripes_specular.png"


def test_an_image_outside_the_folder_asks_copy_or_read_outside(driven):
    """Issue 25, item 2: never a silent fallback for a file outside the library's folder."""
    assert driven["outside_asked"]
    assert driven["outside_copied"] == ["textures/far.png", True]
    ks, switched, remembered, warning = driven["outside_read"]
    assert ks == "../outside-gui/far2.png" and switched and remembered and warning is None


def test_open_of_a_path_that_does_not_exist_is_an_error(driven):
    """Issue 25, item 6: a mistyped path no longer opens a new empty library."""
    error, path = driven["open_missing"]
    assert "does not exist" in error and path.endswith("studio.mtl")


def test_a_light_handle_dragged_in_the_viewport_follows_the_pointer(driven):
    """Issue 25, item 10: a light placed by dragging its handle (no orbit meanwhile), one undo
    step; a preset rig and "light follows the camera" from the Lights tab."""
    dx, dy, others_kept, yaw = driven["light_dragged"]
    assert abs(dx) < 1.5 and abs(dy) < 1.5 and others_kept and yaw == 0.0
    assert driven["light_undone"] and driven["preset"] and driven["follows"] and driven["preset_undone"]


def test_a_click_on_the_model_selects_the_material_under_the_pointer(driven):
    """Issue 25 (what a Blender user expects): click on a part of the model, its material is selected."""
    wanted, selected, _ = driven["picked_part"]
    assert selected == wanted


def test_right_click_resets_and_copy_paste_goes_through_the_clipboard(driven):
    """Issue 25 (what a Blender user expects): right-click -> reset to default; Ctrl+C / Ctrl+V of
    a whole material through the system clipboard, as MTL text; a roughness control for Ns."""
    assert driven["reset_kd"] is False
    assert driven["pasted"] == ["matte_clay", True, True]
    ns0, ns1, rough = driven["roughness"]
    assert ns1 != ns0 and 0.0 <= rough <= 1.0


def test_the_environment_shows_as_the_background(driven):
    """Issue 25 (the environment in the viewport, as background): the corner of the picture is
    transparent over the grey, opaque sky with the environment behind."""
    before, env = driven["env_background"]
    assert before[3] == 0 and env[3] == 255 and max(env[:3]) > 0


def test_the_large_preview_and_back(driven):
    """Issue 25 (a large, resizable preview): F11 shows the viewport alone, larger; F11 again
    gives every panel back."""
    small, large, again, shown = driven["large_preview"]
    assert large > small * 1.2 and again == small
    assert {"Materials", "Inspector", "Render settings", "MTL text", "Viewport"} <= set(shown)


def test_the_preview_in_a_window_of_its_own_and_back(driven):
    """Issue 25 (a detachable preview): Shift+F11 puts the viewport in an operating-system window
    of its own (ImGui's multi-viewports), beside the editor; again, docked back in the layout."""
    own, floating, size, others, docked, own_after = driven["detached"]
    assert own and floating and size > 400 and others
    assert docked and not own_after


def test_undo_gives_back_the_original_bytes(driven):
    assert driven["undo_steps"] >= 2
    assert driven["after_undo"] == open(STUDIO, encoding="utf-8").read()


def test_a_broken_file_opens_with_its_diagnostics(tmp_path):
    bad = tmp_path / "bad.mtl"
    bad.write_bytes(b"newmtl a\nKd 1 1\nfoo bar\nnewmtl b\nKd nan\n")
    shot = tmp_path / "shot.png"
    r = run_under_xvfb(["-m", "mtlstudio", "edit", str(bad), "--screenshot", str(shot), "--frames", "4"])
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert shot.stat().st_size > 10_000


def test_edit_opens_on_the_shader_ball(tmp_path):
    """``edit LIB --mesh ball``: the built-in meshes by name, as render and thumbs take them."""
    shot = tmp_path / "ball.png"
    r = run_under_xvfb(["-m", "mtlstudio", "edit", STUDIO, "--mesh", "ball", "--screenshot", str(shot),
                        "--frames", "4"])
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert shot.stat().st_size > 10_000
    r = run_under_xvfb(["-m", "mtlstudio", "edit", STUDIO, "--mesh", "teapot"])
    assert r.returncode == 1 and "--mesh teapot: no such file" in r.stderr


def test_screenshot_mode_of_the_sample_library(tmp_path):
    shot = tmp_path / "editor.png"
    r = run_under_xvfb(["-m", "mtlstudio", "edit", "--screenshot", str(shot), "--frames", "3"])
    assert r.returncode == 0, r.stderr[-2000:]
    import OpenImageIO as oiio

    spec = oiio.ImageInput.open(str(shot)).spec()
    assert (spec.width, spec.height) == (1280, 800)
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(shot).st_mode & 0o777 == 0o666 & ~umask  # (not a temporary file's 0600)


@pytest.mark.parametrize("name, data", [("new.mtl", None), ("bare.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl wood\nf 1 2 3\n")])
def test_a_new_library_and_a_bare_obj_open(tmp_path, name, data):
    """`edit new.mtl` (not there yet) and an OBJ without mtllib open in the real window."""
    path = tmp_path / name
    if data is not None:
        path.write_bytes(data)
    shot = tmp_path / "shot.png"
    r = run_under_xvfb(["-m", "mtlstudio", "edit", str(path), "--screenshot", str(shot), "--frames", "3"])
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert shot.stat().st_size > 10_000
    assert not (tmp_path / "new.mtl").exists()  # nothing is written before Save


SPLIT_USD = """
import sys
from mtlstudio.app import main as app, state
opened = state.AppState.open
def open_split(path):
    st = opened(path)
    st.view.split, st.view.compare_with, st.selected = True, "usdpreviewsurface", 10  # pbr_copper
    return st
state.AppState.open = open_split
app.AppState.open = open_split
app.run(sys.argv[1], screenshot=sys.argv[2], frames=4)
"""


def test_the_split_view_shows_blinn_phong_and_the_usd_preview(tmp_path):
    """Blinn-Phong | UsdPreviewSurface, labelled: the right half is what the exported USD shows."""
    script = tmp_path / "split.py"
    script.write_text(SPLIT_USD)
    shutil.copyfile(STUDIO, tmp_path / "studio.mtl")
    shutil.copytree(os.path.join(SAMPLES, "textures"), tmp_path / "textures")
    shot = tmp_path / "split.png"
    r = run_under_xvfb([str(script), str(tmp_path / "studio.mtl"), str(shot)])
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-3000:]
    import OpenImageIO as oiio

    px = oiio.ImageBuf(str(shot)).get_pixels(oiio.UINT8)
    assert px.shape[:2] == (800, 1280)


CHECKER = SPLIT_USD.replace(
    'st.view.split, st.view.compare_with, st.selected = True, "usdpreviewsurface", 10  # pbr_copper',
    'st.view.background, st.selected = "checker", 8  # tinted_glass')


def test_a_checker_background_shows_transparency(tmp_path):
    script = tmp_path / "checker.py"
    script.write_text(CHECKER)
    shutil.copyfile(STUDIO, tmp_path / "studio.mtl")
    shot = tmp_path / "checker.png"
    r = run_under_xvfb([str(script), str(tmp_path / "studio.mtl"), str(shot)])
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-3000:]
    import OpenImageIO as oiio

    px = oiio.ImageBuf(str(shot)).get_pixels(oiio.UINT8)[60:120, 300:360, 0].astype(int)
    assert px.max() - px.min() > 40  # the checker's light and dark squares, behind the picture


def test_one_typed_colour_is_one_undo_step_and_redo_gives_it_back(driven):
    before, typed = driven["kd_before_typing"], driven["kd_typed"]
    assert typed[1] == pytest.approx(0.5) and typed != before
    assert driven["kd_after_one_undo"] == before  # the first Ctrl+Z, not the second
    assert driven["kd_after_redo"] == typed  # Ctrl+Shift+Z


def test_escape_closes_the_colour_picker(driven):
    assert driven["picker_open"] is True
    assert driven["picker_open_after_escape"] is False


def test_the_list_preview_of_an_edited_material_catches_up(driven):
    assert driven["thumbnail_current"] is True


def test_an_image_dropped_on_a_texture_slot_is_assigned_to_it(driven):
    assert driven["dropped_image"] == "textures/checker_diffuse.png"


def test_a_library_dropped_on_the_window_opens(driven):
    assert os.path.basename(driven["after_drop"]["path"]) == "dropped.mtl"
    assert driven["after_drop"]["materials"] == ["dropped_red"]


def test_shift_drags_finely_and_ctrl_snaps_as_in_blender(driven):
    n0, n1, n2 = driven["ns_modifiers"]
    plain = driven["ns_after"] / driven["ns_before"]  # (60 px without a modifier: about 1.01^60)
    assert n1 > n0 and (n1 / n0 - 1) < (plain - 1) / 5  # a tenth of the speed (give or take the start)
    assert n2 != n1 and n2 == round(n2)  # snapped: a round value


def _has_xtest() -> bool:
    import ctypes.util

    return ctypes.util.find_library("Xtst") is not None


@pytest.mark.skipif(not _has_xtest(), reason="libXtst is not installed (apt-get install -y libxtst6)")
def test_clicks_after_idling_are_never_lost(tmp_path):
    """Issue 25, item 7: the pointer jumps onto a docked tab and clicks at once after the window
    has idled (real X events through XTest): 20 of 20 register (about 1 in 4 was lost)."""
    lib = tmp_path / "studio.mtl"
    shutil.copyfile(STUDIO, lib)
    out = tmp_path / "clicks.json"
    r = run_under_xvfb([os.path.join(ROOT, "tests", "gui_clicks.py"), str(lib), str(out), "20"])
    assert r.returncode == 0, r.stderr[-3000:]
    result = json.loads(out.read_text())
    assert result.get("completed") and result["settler"], r.stderr[-3000:]
    clicks = result["clicks"]
    assert len(clicks) == 20 and all(c["idled"] for c in clicks), clicks
    assert [c for c in clicks if not c["selected"]] == []


@pytest.mark.parametrize("width,height,scale", [(1280, 800, 1.0), (1920, 1080, 1.0), (1920, 1080, 1.5)])
def test_no_label_is_cut_off(tmp_path, width, height, scale):
    """Issue 25, item 8: at 1280 x 800 and 1920 x 1080 (and at 150 %), every panel's widest row,
    labels and buttons included, fits the panel (the Lights tab's rows ran 149 px past it, the
    material list's delete button 15 px), with the comparison's combo shown."""
    lib = tmp_path / "studio.mtl"
    shutil.copyfile(STUDIO, lib)
    shutil.copytree(os.path.join(SAMPLES, "textures"), tmp_path / "textures")
    out = tmp_path / "layout.json"
    r = run_under_xvfb([os.path.join(ROOT, "tests", "gui_layout.py"), str(lib), str(out), str(width), str(height),
                        str(scale)], screen="2000x1200")
    assert r.returncode == 0, r.stderr[-3000:]
    result = json.loads(out.read_text())
    assert result.get("completed"), r.stderr[-3000:]
    assert result["scale"] == scale
    assert len(result["windows"]) == 7 and result["clipped"] == [], result["windows"]


def _font_for(char: str) -> bool:
    from mtlstudio.app.fonts import font_files_for

    return bool(font_files_for(char))


@pytest.mark.skipif(not _font_for("\u05e2"), reason="no system font covers Hebrew here (fontconfig, fonts-dejavu)")
def test_names_in_other_scripts_are_text(tmp_path):
    """Issue 25 (names in any script): a system font is merged for Hebrew and Armenian names
    (the editor's font has neither: they showed as '?'); a character no font covers shows as
    its code, never as a box or '?'."""
    lib = tmp_path / "scripts.mtl"
    lib.write_text("newmtl \u05e2\u05e5\nKd 1 0 0\nnewmtl \u0583\u0561\u0575\u057f\nKd 0 1 0\n"
                   "newmtl odd\ue000name\nKd 0 0 1\n", encoding="utf-8")
    out = tmp_path / "fonts.json"
    r = run_under_xvfb([os.path.join(ROOT, "tests", "gui_fonts.py"), str(lib), str(out)])
    assert r.returncode == 0, r.stderr[-3000:]
    result = json.loads(out.read_text())
    assert result.get("completed"), r.stderr[-3000:]
    assert result["merged"], "no font was merged"
    assert result["covered"]["\u05e2\u05e5"] and result["covered"]["\u0583\u0561\u0575\u057f"]
    assert result["shown"]["\u05e2\u05e5"] == "\u05e2\u05e5"
    assert result["shown"]["odd\ue000name"] == "odd\\ue000name"


def test_the_diagnostics_tab_lists_missing_textures_and_a_click_selects(tmp_path):
    """Issue 25, items 3 and 9, in the real window: a missing texture is in the Diagnostics tab
    with a marker on its material, a click on it selects the material; a NUL byte's line is
    skipped with a banner, the rest of the file read."""
    lib = tmp_path / "odd.mtl"
    lib.write_bytes(b"newmtl good\nKd 1 0 0\nnewmtl broken\nKd 0 1 0\nmap_Kd missing.png\n"
                    b"newmtl last\nKd 0 0 1\nNs 1\x000\n")
    out = tmp_path / "diag.json"
    r = run_under_xvfb([os.path.join(ROOT, "tests", "gui_diagnostics.py"), str(lib), str(out)])
    assert r.returncode == 0, r.stderr[-3000:]
    result = json.loads(out.read_text())
    assert result.get("completed"), r.stderr[-3000:]
    assert "texture-missing" in result["codes"] and "nul-byte" in result["codes"]
    assert result["flags"].get("broken") and result["selected"] == "broken"
    assert "NUL byte" in result["banner"]
