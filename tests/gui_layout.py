"""What is cut off in the editor's panels (run under Xvfb by test_editor_gui.py).

Usage: python gui_layout.py LIB.mtl RESULT.json WIDTH HEIGHT SCALE.  It opens the editor on
LIB.mtl at WIDTH x HEIGHT with the UI scale SCALE (1.0 = 100 %), shows each panel in turn (both
tabs of the docked pairs) with a textured material selected and the comparison on, and lists
every panel whose content (its widest row, labels included) is wider than the panel.  (Combo
choices too long for their combo are cut with an ellipsis by construction: panels.fitted_combo.)"""

import sys

from imgui_bundle import hello_imgui, imgui

from gui_run import run_steps

lib, result_path, width, height, scale = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), \
    float(sys.argv[5])
WINDOWS = ("Materials", "Lights", "Viewport", "Inspector", "Render settings", "MTL text", "Diagnostics")


def steps(ctx, ed, result):
    result.update(clipped=[], windows={})
    ed.set_ui_scale(scale)
    ed.state.view.split = True  # (the comparison's combo shown too)
    ctx.yield_(3)
    ctx.set_ref("Materials")
    ctx.item_click("**/checker_wood##3")
    ctx.yield_(2)
    docking = hello_imgui.get_runner_params().docking_params
    for name in WINDOWS:
        docking.focus_dockable_window(name)
        ctx.yield_(3)
        win = imgui.internal.find_window_by_name(name)
        # the widest row the window's content asked for (labels included) against the width it has
        wanted, has = win.content_size_ideal.x, win.work_rect.max.x - win.work_rect.min.x
        result["windows"][name] = [wanted, has]
        if wanted > has + 1.0:
            result["clipped"].append([name, wanted - has])
    result["scale"] = ed.ui_scale


run_steps(lib, result_path, steps, size=(width, height))
