"""Drives the real editor window with the ImGui test engine (run under Xvfb by test_editor_gui.py).

Usage: python gui_driver.py LIB.mtl RESULT.json.  It opens the editor on LIB.mtl, drags the Ns
slider and edits Kd through the inspector, saves (Ctrl+S), undoes (Ctrl+Z) and saves again,
recording what the model, the preview and the program cache did into RESULT.json.
"""

import json
import sys

import numpy as np
from imgui_bundle import hello_imgui, imgui

from mtlstudio.app import main as app

lib, result_path = sys.argv[1], sys.argv[2]
result = {}


def register(ed):
    te = imgui.test_engine
    engine = hello_imgui.get_imgui_test_engine()
    test = te.register_test(engine, "editor", "tweak-save-undo")

    def preview(ctx):
        """The preview's pixels, read by the editor on its GL thread at its next redraw."""
        ed.viewport.request_frame()  # (a redraw, read on the GL thread)
        ctx.yield_(3)
        return ed.viewport.captured.astype(np.int32)

    def run(ctx):
        st = ed.state
        ctx.set_ref("Materials")
        ctx.item_click("**/glossy_plastic##1")
        ctx.yield_(2)
        result["selected"] = st.material.name
        before_px = preview(ctx)
        compiles = ed.renderer.programs.compiles
        result["ns_before"] = st.material.get("Ns")
        ctx.set_ref("Inspector")
        ctx.item_drag_with_delta("**/Ns  Shininess", imgui.ImVec2(60, 0))
        ctx.yield_(2)
        result["ns_after"] = st.material.get("Ns")
        ctx.item_input_value("**/Kd  Diffuse/##X", 0.9)
        ctx.yield_(2)
        result["kd_after"] = list(st.material.get("Kd").rgb)
        result["compiled_during_edits"] = ed.renderer.programs.compiles - compiles
        after_px = preview(ctx)
        assert after_px.shape == before_px.shape
        result["preview_changed"] = int(np.abs(after_px - before_px).max())
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.s)
        ctx.yield_(2)
        result["saved"] = open(lib, "rb").read().decode("utf-8", "replace")
        undo_steps = len(st.undo)
        for _ in range(undo_steps):
            ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
            ctx.yield_(1)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.s)
        ctx.yield_(2)
        result["after_undo"] = open(lib, "rb").read().decode("utf-8", "replace")
        result["undo_steps"] = undo_steps
        # the texture picker: "..." next to map_Ks, then a file of the library's folder
        ctx.set_ref("Inspector")
        ctx.item_click("**/map_Ks/...")
        ctx.yield_(2)
        ctx.set_ref("//Choose a texture")
        ctx.item_click("**/textures\\/stripes_specular.png")
        ctx.yield_(2)
        tm = st.material.get("map_Ks")
        result["picked"] = None if tm is None else tm.path
        hello_imgui.get_runner_params().app_shall_exit = True

    test.test_func = run
    te.queue_test(engine, test)


app.run(lib, register_tests=register, frames=600)
json.dump(result, open(result_path, "w"))
