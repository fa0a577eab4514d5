"""Drives the real editor window with the ImGui test engine (run under Xvfb by test_editor_gui.py).

Usage: python gui_driver.py LIB.mtl RESULT.json.  It opens the editor on LIB.mtl, drags the Ns
slider and edits Kd through the inspector, saves (Ctrl+S), undoes (Ctrl+Z) and saves again, picks
a texture, types a colour and undoes / redoes it, opens the colour picker and closes it with
Escape, and drops another library on the window (through GLFW's drop callback), recording what
the model, the preview and the program cache did into RESULT.json.
"""

import ctypes
import json
import os
import sys

import numpy as np
from imgui_bundle import hello_imgui, imgui

from mtlstudio.app import main as app

lib, result_path = sys.argv[1], sys.argv[2]
ROOT_SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "mtlstudio", "samples")
result = {}


def any_popup_open() -> bool:
    return imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id | imgui.PopupFlags_.any_popup_level)


def drop_through_glfw(paths):
    """What GLFW does when files are dropped on the window: call the window's drop callback (the
    one the editor registered, fetched back from GLFW itself) with their paths."""
    import imgui_bundle

    glfw = ctypes.CDLL(os.path.join(os.path.dirname(imgui_bundle.__file__), "libglfw.so.3"))
    win = ctypes.c_void_p(hello_imgui.get_glfw_window_address())
    callback_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_char_p))
    glfw.glfwSetDropCallback.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    glfw.glfwSetDropCallback.restype = ctypes.c_void_p
    current = glfw.glfwSetDropCallback(win, None)
    glfw.glfwSetDropCallback(win, current)
    assert current, "the editor registered no drop callback"
    names = (ctypes.c_char_p * len(paths))(*[os.fsencode(p) for p in paths])
    callback_type(current)(win, len(paths), names)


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
        try:
            steps(ctx)
        finally:  # (an exception in a step ends the window too: the test fails at once, not on a timeout)
            hello_imgui.get_runner_params().app_shall_exit = True

    def steps(ctx):
        st = ed.state
        ctx.set_ref("Materials")
        ctx.item_click("**/glossy_plastic##1")
        ctx.yield_(2)
        result["selected"] = st.material.name
        # every inspector row (label and +/x button) fits the panel at 1280 px: nothing is cut off
        win = imgui.internal.find_window_by_name("Inspector")
        result["inspector_fits"] = [win.content_size_ideal.x, win.work_rect.max.x - win.work_rect.min.x]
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
        undo_steps = len(st.library.undo)
        for _ in range(undo_steps):
            ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
            ctx.yield_(1)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.s)
        ctx.yield_(2)
        result["after_undo"] = open(lib, "rb").read().decode("utf-8", "replace")
        result["undo_steps"] = undo_steps
        # the texture browser: "..." next to map_Ks, into the textures folder, a file, OK
        ctx.set_ref("Inspector")
        ctx.item_click("**/map_Ks/...")
        ctx.yield_(2)
        ctx.set_ref("//Choose the map_Ks texture")
        ctx.item_click("**/[textures]##d")
        ctx.yield_(2)
        ctx.item_click("**/stripes_specular.png")
        ctx.item_click("**/OK")
        ctx.yield_(2)
        tm = st.material.get("map_Ks")
        result["picked"] = None if tm is None else tm.path
        # one typed colour is one undo step; Ctrl+Shift+Z gives it back
        ctx.set_ref("Inspector")
        result["kd_before_typing"] = list(st.material.get("Kd").rgb)
        ctx.item_input_value("**/Kd  Diffuse/##Y", 0.5)
        ctx.yield_(2)
        result["kd_typed"] = list(st.material.get("Kd").rgb)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        result["kd_after_one_undo"] = list(st.material.get("Kd").rgb)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.z)
        ctx.yield_(2)
        result["kd_after_redo"] = list(st.material.get("Kd").rgb)
        # the colour picker opens from the swatch and Escape closes it
        # (the swatch right of the three fields; the test engine does not list it by name)
        z = ctx.item_info("**/Kd  Diffuse/##Z").rect_full
        spacing = imgui.get_style().item_inner_spacing.x
        ctx.mouse_move_to_pos(imgui.ImVec2(z.max.x + spacing + (z.max.y - z.min.y) / 2, (z.min.y + z.max.y) / 2))
        ctx.mouse_click(0)
        ctx.yield_(2)
        result["picker_open"] = any_popup_open()
        ctx.key_press(imgui.Key.escape)
        ctx.yield_(2)
        result["picker_open_after_escape"] = any_popup_open()
        # Blender's modifiers on a drag: Shift is fine (a tenth), Ctrl (pressed once the drag began:
        # Ctrl+click types a value) snaps to round values
        ctx.set_ref("Inspector")
        n0 = st.material.get("Ns")
        ctx.key_down(imgui.Key.mod_shift)
        ctx.item_drag_with_delta("**/Ns  Shininess", imgui.ImVec2(60, 0))
        ctx.key_up(imgui.Key.mod_shift)
        ctx.yield_(2)
        n1 = st.material.get("Ns")
        r = ctx.item_info("**/Ns  Shininess").rect_full
        ctx.mouse_move_to_pos(imgui.ImVec2((r.min.x + r.max.x) / 2, (r.min.y + r.max.y) / 2))
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos(imgui.ImVec2((r.min.x + r.max.x) / 2 + 10, (r.min.y + r.max.y) / 2))
        ctx.key_down(imgui.Key.mod_ctrl)
        ctx.mouse_move_to_pos(imgui.ImVec2((r.min.x + r.max.x) / 2 + 47, (r.min.y + r.max.y) / 2))
        ctx.yield_(2)
        ctx.mouse_up(0)
        ctx.key_up(imgui.Key.mod_ctrl)
        ctx.yield_(2)
        result["ns_modifiers"] = [n0, n1, st.material.get("Ns")]
        # a light's handle dragged in the viewport: the light turns so its handle follows the
        # pointer, one undo step; a preset rig; the rig following the camera
        from mtlstudio.app import light_handles

        x0, y0, size = ed.viewport.picture
        lights_before = list(st.view.lights)
        hx, hy = light_handles.mark(st.scene_lights()[0], st.camera(), size)
        ctx.mouse_move_to_pos(imgui.ImVec2(x0 + hx, y0 + hy))
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos(imgui.ImVec2(x0 + hx - 40, y0 + hy + 30))
        ctx.mouse_up(0)
        ctx.yield_(2)
        x0, y0, size = ed.viewport.picture
        after = light_handles.mark(st.scene_lights()[0], st.camera(), size)
        result["light_dragged"] = [after[0] - (hx - 40), after[1] - (hy + 30), st.view.lights[1:] == lights_before[1:],
                                   st.view.yaw]
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        result["light_undone"] = st.view.lights == lights_before
        hello_imgui.get_runner_params().docking_params.focus_dockable_window("Lights")
        ctx.yield_(3)
        ctx.set_ref("Lights")
        ctx.combo_click("preset/three-point")
        ctx.yield_(2)
        result["preset"] = st.view.lights == list(light_handles.PRESETS["three-point"])
        ctx.item_click("**/light follows the camera")
        ctx.yield_(2)
        result["follows"] = st.view.lights_follow
        ctx.item_click("**/light follows the camera")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)  # (the studio rig back)
        ctx.yield_(2)
        result["preset_undone"] = st.view.lights == lights_before
        hello_imgui.get_runner_params().docking_params.focus_dockable_window("Materials")
        ctx.yield_(3)
        # the list's preview of the edited material catches up once the edit settles
        ctx.sleep_no_skip(0.4, 0.05)
        index = st.selected
        key = (st.folder, st.material.head.raw, tuple(ln.raw for ln in st.material.lines))
        result["thumbnail_current"] = ed.viewport.thumbs.get(index, (None,))[0] == key
        # an image dropped on a texture slot's field is assigned to it, relative to the library
        ctx.set_ref("Inspector")
        ctx.mouse_move("**/map_Kd/##text")
        ctx.yield_(2)
        drop_through_glfw([os.path.join(os.path.dirname(lib), "textures", "checker_diffuse.png")])
        ctx.yield_(2)
        tm = st.material.get("map_Kd")
        result["dropped_image"] = None if tm is None else tm.path
        # right-click a row: reset it to its default; Ctrl+C on a material, Ctrl+V on another (the
        # system clipboard); the roughness control sets Ns through the export's mapping
        ctx.set_ref("Inspector")
        ctx.item_click("**/Kd  Diffuse/##X", imgui.MouseButton_.right)
        ctx.yield_(2)
        ctx.item_click("//$FOCUSED/Reset Kd to its default")
        ctx.yield_(2)
        result["reset_kd"] = "Kd" in st.material
        ctx.set_ref("Materials")
        ctx.item_click("**/checker_wood##3")
        ctx.yield_(2)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.c)
        ctx.yield_(2)
        copied = {ln.key: ln.text for ln in st.material.lines if ln.key and ln.key != "newmtl"}
        clip_text = imgui.get_clipboard_text()
        ctx.item_click("**/matte_clay##0")
        ctx.yield_(2)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.v)
        ctx.yield_(2)
        result["pasted"] = [st.material.name, {ln.key: ln.text for ln in st.material.lines
                                               if ln.key and ln.key != "newmtl"} == copied,
                            clip_text.startswith("newmtl checker_wood")]
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        ns0 = st.material.get("Ns")
        ctx.set_ref("Inspector")
        ctx.item_drag_with_delta("**/roughness (sets Ns)", imgui.ImVec2(-40, 0))
        ctx.yield_(2)
        from mtlstudio.usd.mapping import roughness_from_ns

        result["roughness"] = [ns0, st.material.get("Ns"), roughness_from_ns(st.material.get("Ns") or 0.0)]
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        ctx.set_ref("Materials")
        ctx.item_click("**/glossy_plastic##1")
        ctx.yield_(2)
        # an image outside the library's folder: dropped, it asks; "copy" brings it into textures/
        far = os.path.join(os.path.dirname(os.path.dirname(lib)), "outside-gui")
        os.makedirs(far, exist_ok=True)
        for name in ("far.png", "far2.png"):
            with open(os.path.join(os.path.dirname(lib), "textures", "checker_diffuse.png"), "rb") as f, \
                    open(os.path.join(far, name), "wb") as g:
                g.write(f.read())
        ctx.set_ref("Inspector")
        ctx.mouse_move("**/map_Kd/##text")
        ctx.yield_(2)
        drop_through_glfw([os.path.join(far, "far.png")])
        ctx.yield_(2)
        result["outside_asked"] = ed.prompt is not None and ed.prompt.kind == "outside"
        ctx.set_ref("//Outside the library's folder")
        ctx.item_click("**/Copy it beside the library (textures\\/far.png)")
        ctx.yield_(2)
        result["outside_copied"] = [st.material.get("map_Kd").path,
                                    os.path.isfile(os.path.join(os.path.dirname(lib), "textures", "far.png"))]
        # typed in the browser: "read outside" switches the library (remembered) and the preview reads it
        ctx.set_ref("Inspector")
        ctx.item_click("**/map_Ks/...")
        ctx.yield_(2)
        ctx.set_ref("//Choose the map_Ks texture")
        ctx.item_input_value("**/##path", os.path.join(far, "far2.png"))  # (and Enter: chosen)
        ctx.yield_(2)
        ctx.set_ref("//Outside the library's folder")
        ctx.item_click("**/Read outside the folder for this library")
        ctx.yield_(2)
        from mtlstudio.app import outside
        from mtlstudio.preview.material import MapSlot

        ks = st.material.get("map_Ks").path
        _, warning = ed.viewport.textures_for(st.folder, st.read_outside).load(MapSlot("map_Ks", ks, False))
        result["outside_read"] = [ks, st.read_outside, outside.allowed(lib), warning]
        # File > Open of a path that does not exist: said in red, nothing opened
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.s)
        ctx.yield_(2)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.o)
        ctx.yield_(2)
        ctx.set_ref("//Open")
        ctx.item_input_value("**/##path", os.path.join(os.path.dirname(lib), "no_such.mtl"))  # (and Enter)
        ctx.item_click("**/OK")  # (OK says the same)
        ctx.yield_(2)
        result["open_missing"] = [ed.prompt.error if ed.prompt is not None else None, ed.state.library.path]
        ctx.item_click("**/Cancel")
        ctx.yield_(2)
        # the environment as the background: the corners show the sky, not the grey behind a transparent picture
        corner_before = preview(ctx)[2, 2].tolist()
        st.view.background = "environment"
        corner_env = preview(ctx)[2, 2].tolist()
        st.view.background = "grey"
        result["env_background"] = [corner_before, corner_env]
        # View > Large preview (F11): the viewport alone, a larger picture; F11 again: as it was
        small = ed.viewport.picture[2]
        ctx.key_press(imgui.Key.f11)
        ctx.yield_(4)
        large = ed.viewport.picture[2]
        ctx.key_press(imgui.Key.f11)
        ctx.yield_(4)
        shown = [w.label for w in hello_imgui.get_runner_params().docking_params.dockable_windows if w.is_visible]
        result["large_preview"] = [small, large, ed.viewport.picture[2], shown]
        # View > Preview in its own window (Shift+F11): an operating-system window of its own, the
        # picture drawn there; Shift+F11 again: docked back
        ctx.key_press(imgui.Key.mod_shift | imgui.Key.f11)
        ctx.yield_(8)
        win = imgui.internal.find_window_by_name("Viewport")
        detached = [ed.preview_detached(), win.dock_id == 0, ed.viewport.picture[2],
                    hello_imgui.get_runner_params().docking_params.dockable_window_of_name("Materials").is_visible]
        ctx.key_press(imgui.Key.mod_shift | imgui.Key.f11)
        ctx.yield_(8)
        detached.append(imgui.internal.find_window_by_name("Viewport").dock_id != 0)
        detached.append(ed.preview_detached())
        result["detached"] = detached
        # a click on the model selects the material of the part under the pointer (a drag still orbits)
        from mtlstudio.app.picking import part_under

        ed.show_model(os.path.join(ROOT_SAMPLES, "studio_scene.obj"))
        ctx.yield_(3)
        x0, y0, size = ed.viewport.picture
        parts = ed.viewport.model(st.view.model, st.view.up_axis)
        names = [m.name for m in st.materials]
        target = None
        for y in range(size // 8, size, size // 16):
            for x in range(size // 8, size, size // 16):
                i = part_under(parts, st.camera(), size, x, y)
                if i is not None and parts[i][0] in names and names.index(parts[i][0]) != st.selected:
                    target = (x, y, parts[i][0])
                    break
            if target:
                break
        ctx.mouse_move_to_pos(imgui.ImVec2(x0 + target[0], y0 + target[1]))
        ctx.mouse_click(0)
        ctx.yield_(2)
        result["picked_part"] = [target[2], st.material.name, st.view.yaw == st.view.yaw]
        # a library dropped on the window opens (saved first: unsaved edits would ask)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.s)
        ctx.yield_(2)
        other = os.path.join(os.path.dirname(lib), "dropped.mtl")
        with open(other, "w") as f:
            f.write("newmtl dropped_red\nKd 1 0 0\n")
        drop_through_glfw([other])
        ctx.yield_(3)
        result["after_drop"] = {"path": st.library.path if ed.state is st else ed.state.library.path,
                                "materials": [m.name for m in ed.state.materials]}
        result["completed"] = True
        hello_imgui.get_runner_params().app_shall_exit = True

    test.test_func = run
    te.queue_test(engine, test)


app.run(lib, register_tests=register, frames=4000)  # (the test ends it sooner)
json.dump(result, open(result_path, "w"))
