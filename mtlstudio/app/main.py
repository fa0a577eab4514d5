"""``mtlstudio edit``: the material editor (Dear ImGui through imgui-bundle, preview with moderngl).

``state.py`` holds the plain data and the edits; ``panels.py`` draws the panels from it (no GL);
``viewport.py`` is the GL side, made in ``post_init`` (the window's own context) and freed in
``before_exit``.  This module is the shell: the window, its docking layout, menus, shortcuts and
prompts.  Every change shows in the next frame; a slider only changes uniforms, so dragging
compiles nothing.
"""

from __future__ import annotations

import os

from mtlstudio.app import panels
from mtlstudio.app.actions import FileActions
from mtlstudio.app.state import AppState


class Editor(FileActions):
    """The running editor: its state, the window's viewport and the frame counter."""

    def __init__(self, state: AppState, *, frames: int | None = None, screenshot: str | None = None,
                 seconds: float | None = None):
        self.state = state
        self.frames = frames
        self.stop_at = None if seconds is None else __import__("time").perf_counter() + seconds
        self.screenshot = screenshot
        self.frame = 0
        self.frame_times: list[float] = []  # seconds between swaps (benchmarks/bench_editor.py)
        self.last_swap = None
        self.viewport = None
        self.new_name = ""
        self.picking = None  # the map slot whose file is being chosen
        self.asking_exit = False  # the unsaved-changes prompt is open
        self.asking_reload = False  # the file changed on disk while we have edits
        self.asking_path = False  # a path prompt is to open (Save As, Open, Export...)
        self.save_as_path = ""  # the path being typed
        self.path_action = None  # (title, label, what to do with the path: True when done)
        self.then_quit = False  # quit once the Save As is done
        self.asking_discard = False  # New / Open with unsaved edits: discard them first?
        self.after_discard = None
        self.hovered_slot = None  # the texture slot under the mouse (where a dropped image goes)
        self.title = None  # the window title shown (with * while there are unsaved edits)

    @property
    def renderer(self):
        """The viewport's GL renderer (None before the window exists)."""
        return None if self.viewport is None else self.viewport.renderer

    # -- lifetime -------------------------------------------------------------------------
    def post_init(self):
        import moderngl

        from mtlstudio.app.viewport import Viewport

        self.viewport = Viewport(moderngl.create_context())  # the window's context
        from imgui_bundle import imgui

        from mtlstudio.app import window

        # keyboard navigation: Tab / arrows between fields, and Escape closes a colour picker (or
        # any popup that is not a question)
        imgui.get_io().config_flags |= imgui.ConfigFlags_.nav_enable_keyboard
        window.on_drop(self.dropped)

    @staticmethod
    def setup_style():
        """The default theme, with window backgrounds drawn by the clear colour instead of by ImGui:
        on a software rasteriser, filling every docked window again costs more than the rest of
        the frame (docs/benchmarks.md, design measurements)."""
        from imgui_bundle import hello_imgui, imgui

        hello_imgui.imgui_default_settings.setup_default_imgui_style()
        style = imgui.get_style()
        bg = style.color_(imgui.Col_.window_bg)
        hello_imgui.get_runner_params().imgui_window_params.background_color = imgui.ImVec4(bg.x, bg.y, bg.z, 1.0)
        for c in (imgui.Col_.window_bg, imgui.Col_.child_bg, imgui.Col_.docking_empty_bg, imgui.Col_.menu_bar_bg,
                  imgui.Col_.scrollbar_bg):
            col = style.color_(c)
            style.set_color_(c, imgui.ImVec4(col.x, col.y, col.z, 0.0))

    def before_exit(self):
        self.viewport = None

    def confirm_exit(self) -> bool:
        """Called when the window is asked to close: with unsaved changes, ask first (a modal)."""
        if self.state.dirty:
            self.asking_exit = True
            return False
        return True

    def prompts(self):
        """The modal questions: unsaved changes on exit, a file changed on disk under our edits."""
        from imgui_bundle import hello_imgui

        st = self.state

        def quit_app():
            hello_imgui.get_runner_params().app_shall_exit = True

        def stop_asking_exit():
            self.asking_exit = False

        def reload():
            st.load()
            self.asking_reload = False

        def keep():
            self.asking_reload = False

        def save_and_quit():
            self.then_quit = True
            if self.save():
                quit_app()
            self.asking_exit = False

        _modal("Unsaved changes", self.asking_exit, f"{st.title} has unsaved changes.",
               [("Save and quit", save_and_quit, True), ("Quit without saving", quit_app, False),
                ("Cancel", stop_asking_exit, True)])
        _modal("Changed on disk", self.asking_reload,
               f"{st.title} changed on disk, and you have edits.",
               [("Reload (drop my edits)", reload, True), ("Keep my edits", keep, True)])

        def discard():
            self.asking_discard = False
            self.after_discard()

        def keep_editing():
            self.asking_discard = False

        _modal("Discard changes?", self.asking_discard, f"{st.title} has unsaved changes.",
               [("Discard them", discard, True), ("Cancel", keep_editing, True)])
        self.path_prompt()

    def save(self, path: str | None = None) -> bool:
        """Save; an untitled library asks where first (False: not saved yet)."""
        from mtlstudio.app import recent
        from mtlstudio.app.state import NeedsPath

        try:
            self.state.save(path)
        except NeedsPath:
            self.ask_path("Save as", "Save the library as:", self.state.suggested_path(), self.save_as)
            return False
        except OSError as e:
            self.state.message = f"not saved: {e}"
            return False
        recent.add(self.state.path)
        return True

    def save_as(self, path: str) -> bool:
        from imgui_bundle import hello_imgui

        if not self.save(path):
            return False
        if self.then_quit:
            hello_imgui.get_runner_params().app_shall_exit = True
        return True

    def ask_path(self, title: str, label: str, default: str, action) -> None:
        """Ask for a path in a modal; ``action(path)`` runs on OK (True: done, the modal closes)."""
        self.save_as_path, self.path_action, self.asking_path = default, (title, label, action), True

    def path_prompt(self):
        from imgui_bundle import imgui

        if self.path_action is None:
            return
        title, label, action = self.path_action
        if self.asking_path:
            imgui.open_popup(title)
            self.asking_path = False
        if imgui.begin_popup_modal(title, None, imgui.WindowFlags_.always_auto_resize)[0]:
            imgui.text(label)
            imgui.set_next_item_width(520)
            _, self.save_as_path = imgui.input_text("##path", self.save_as_path)
            if imgui.button("OK") and self.save_as_path.strip():
                if action(os.path.abspath(os.path.expanduser(self.save_as_path.strip()))):
                    imgui.close_current_popup()
                    self.path_action = None
            imgui.same_line()
            if imgui.button("Cancel"):
                self.then_quit = False
                self.path_action = None
                imgui.close_current_popup()
            imgui.end_popup()

    def discard_then(self, action) -> None:
        """Run ``action`` now, or after asking when the library has unsaved edits."""
        if self.state.dirty:
            self.after_discard, self.asking_discard = action, True
        else:
            action()

    # -- the panels ---------------------------------------------------------------------
    def draw_viewport(self):
        from imgui_bundle import imgui

        if self.viewport is None:
            imgui.text("no material")
            return
        self.viewport.draw(self.state)

    def texture_thumbnail(self, key, tm):
        if self.viewport is not None:
            self.viewport.texture_thumbnail(key, tm, self.state)

    def draw_materials(self):
        if self.viewport is not None:
            self.viewport.thumb_budget = 2  # (the list's previews fill in, two a frame)
        panels.draw_materials(self.state, self)

    def material_thumbnail(self, index: int):
        """The list's preview of material ``index`` (an ImGui texture), or None (not drawn yet)."""
        if self.viewport is None:
            return None
        tex = self.viewport.material_thumbnail(self.state, index)
        return None if tex is None else tex.glo

    def draw_inspector(self):
        panels.draw_inspector(self.state, self)

    def draw_lights(self):
        panels.draw_lights(self.state)

    def draw_settings(self):
        panels.draw_settings(self.state)

    def draw_text(self):
        panels.draw_text(self.state)

    def draw_diagnostics(self):
        panels.draw_diagnostics(self.state)

    def status(self):
        from imgui_bundle import imgui

        from mtlstudio.app import window

        st = self.state
        dirty = st.dirty  # (one comparison of the whole document a frame, not two)
        imgui.text(status_line(st, dirty))
        title = f"mtlstudio - {st.title}{' *' if dirty else ''}"
        if title != self.title and self.viewport is not None:
            window.set_title(title)
            self.title = title

    # -- menus and keys -------------------------------------------------------------------
    def menus(self):
        from imgui_bundle import imgui

        st = self.state
        if imgui.begin_menu("File"):
            if imgui.menu_item("New", "Ctrl+N", False)[0]:
                self.discard_then(self.new_library)
            if imgui.menu_item("Open...", "Ctrl+O", False)[0]:
                self.discard_then(lambda: self.ask_path("Open", "Open a library (.mtl) or a model (.obj):",
                                                        st.folder + os.sep, self.open_file))
            if imgui.begin_menu("Open Recent"):
                from mtlstudio.app import recent

                items = recent.load()
                if not items:
                    imgui.menu_item("(none yet)", "", False, False)
                for p in items:
                    if imgui.menu_item(p, "", False)[0]:
                        self.discard_then(lambda p=p: self.open_file(p))
                imgui.end_menu()
            imgui.separator()
            if imgui.menu_item("Save", "Ctrl+S", False)[0]:
                self.save()
            if imgui.menu_item("Save as...", "", False)[0]:
                self.ask_path("Save as", "Save the library as:", st.suggested_path(), self.save_as)
            if imgui.menu_item("Reload", "", False, st.path is not None)[0]:
                if st.dirty:
                    self.asking_reload = True  # the same question as a change on disk
                else:
                    st.load()
            imgui.separator()
            if imgui.menu_item("Export USD...", "", False)[0]:
                self.ask_path("Export USD", "Write the USD file (.usda or .usdc):",
                              os.path.splitext(st.suggested_path())[0] + ".usda", self.export_usd_to)
            if imgui.menu_item("Export thumbnails...", "", False)[0]:
                self.ask_path("Export thumbnails", "Write a thumbnail per material into the folder:",
                              os.path.join(st.folder, "thumbs", os.path.splitext(st.title)[0]), self.thumbnails_to)
            imgui.separator()
            if imgui.menu_item("Quit", "", False)[0] and self.confirm_exit():
                from imgui_bundle import hello_imgui

                hello_imgui.get_runner_params().app_shall_exit = True
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            if imgui.menu_item("Undo", "Ctrl+Z", False, bool(st.undo))[0]:
                st.do_undo()
            if imgui.menu_item("Redo", "Ctrl+Shift+Z", False, bool(st.redo))[0]:
                st.do_redo()
            imgui.end_menu()
        if imgui.begin_menu("View"):  # the panels, to show again one that was closed
            from imgui_bundle import hello_imgui

            for w in hello_imgui.get_runner_params().docking_params.dockable_windows:
                if imgui.menu_item(w.label, "", w.is_visible)[0]:
                    w.is_visible = not w.is_visible
            if imgui.menu_item("Frame the mesh", "F", False)[0]:
                st.frame()
            imgui.end_menu()

    def shortcuts(self):
        from imgui_bundle import imgui

        st = self.state
        ctrl = imgui.Key.mod_ctrl
        shift = imgui.Key.mod_shift
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.s):
            self.save()
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.n):
            self.discard_then(self.new_library)
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.o):
            self.discard_then(lambda: self.ask_path("Open", "Open a library (.mtl) or a model (.obj):",
                                                    self.state.folder + os.sep, self.open_file))
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.z):
            st.do_undo()
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.y) or imgui.is_key_chord_pressed(ctrl | shift | imgui.Key.z):
            st.do_redo()
        if not imgui.get_io().want_text_input and imgui.is_key_pressed(imgui.Key.f, False):
            st.frame()

    def after_frame(self):
        from imgui_bundle import hello_imgui

        import time

        now = time.perf_counter()
        if self.last_swap is not None:
            self.frame_times.append(now - self.last_swap)
        self.last_swap = now
        self.frame += 1
        st = self.state
        if st.changed_on_disk():
            if st.dirty:
                self.asking_reload = True
                st.mtime = os.stat(st.path).st_mtime if os.path.exists(st.path) else 0.0
            else:
                st.load()
                st.message = "reloaded: the file changed on disk"
        if (self.frames is not None and self.frame >= self.frames) or (self.stop_at is not None and
                                                                       now >= self.stop_at):
            hello_imgui.get_runner_params().app_shall_exit = True


def status_line(st, dirty: bool | None = None) -> str:
    """``studio.mtl *  |  saved studio.mtl``: the file, a star while it has unsaved edits, the last message."""
    dirty = st.dirty if dirty is None else dirty
    return f"{st.title}{' *' if dirty else ''}" + (f"  |  {st.message}" if st.message else "")


def _modal(title: str, asking: bool, text: str, buttons) -> None:
    """A modal question: ``text`` and a row of ``(label, action, closes)`` buttons."""
    from imgui_bundle import imgui

    if asking:
        imgui.open_popup(title)
    if imgui.begin_popup_modal(title, None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(text)
        for k, (label, action, closes) in enumerate(buttons):
            if k:
                imgui.same_line()
            if imgui.button(label):
                action()
                if closes:
                    imgui.close_current_popup()
        imgui.end_popup()


def run(path: str | None = None, *, screenshot: str | None = None, frames: int | None = None,
        size=(1280, 800), register_tests=None, seconds: float | None = None) -> Editor:
    """The editor window; ``frames`` / ``seconds``: close after that many frames / that long
    (benchmarks, screenshots; with ``seconds`` the window idles as an artist's would)."""
    from imgui_bundle import hello_imgui, imgui

    state = AppState.open(path)
    ed = Editor(state, frames=frames if frames is not None else (3 if screenshot else None), screenshot=screenshot,
                seconds=seconds)
    rp = hello_imgui.RunnerParams()
    rp.app_window_params.window_title = f"mtlstudio - {state.title}"
    rp.app_window_params.window_geometry.size = size
    rp.imgui_window_params.default_imgui_window_type = \
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    rp.imgui_window_params.show_menu_bar = True
    # our menus, File first (hello_imgui's app and View menus would come before it); View is ours
    rp.imgui_window_params.show_menu_app = False
    rp.imgui_window_params.show_menu_view = False
    # a status bar: the file (with * while it has unsaved edits) and the last save / export /
    # reload message (they went to the Diagnostics tab, usually hidden)
    rp.imgui_window_params.show_status_bar = True
    rp.imgui_window_params.show_status_fps = False
    rp.callbacks.show_status = ed.status
    rp.ini_disable = True
    # idle: with no input the window redraws once a second (a frame's CPU cost on llvmpipe:
    # docs/benchmarks.md; the viewport only re-renders when something it shows changed); any input,
    # a drag included, wakes it at full rate
    rp.fps_idling.enable_idling = ed.frames is None and register_tests is None
    rp.fps_idling.fps_idle = 1.0
    rp.callbacks.post_init = ed.post_init
    rp.callbacks.setup_imgui_style = ed.setup_style
    rp.callbacks.before_exit = ed.before_exit
    rp.callbacks.confirm_exit = ed.confirm_exit
    rp.callbacks.show_menus = ed.menus
    rp.callbacks.pre_new_frame = lambda: None
    rp.callbacks.after_swap = ed.after_frame

    def splits():
        s = []
        for node, new, d, ratio in (("MainDockSpace", "Left", imgui.Dir.left, 0.18),
                                    ("MainDockSpace", "Right", imgui.Dir.right, 0.42),
                                    ("Right", "RightBottom", imgui.Dir.down, 0.30),
                                    ("MainDockSpace", "Bottom", imgui.Dir.down, 0.25)):
            sp = hello_imgui.DockingSplit()
            sp.initial_dock, sp.new_dock, sp.direction, sp.ratio = node, new, d, ratio
            s.append(sp)
        return s

    def window(label, dock, fn):
        w = hello_imgui.DockableWindow()
        w.label, w.dock_space_name, w.gui_function = label, dock, fn
        return w

    def viewport():
        ed.shortcuts()
        ed.prompts()
        ed.draw_viewport()

    rp.docking_params.docking_splits = splits()
    rp.docking_params.dockable_windows = [
        window("Materials", "Left", ed.draw_materials),
        window("Lights", "Left", ed.draw_lights),
        window("Viewport", "MainDockSpace", viewport),
        window("Inspector", "Right", ed.draw_inspector),
        window("Render settings", "RightBottom", ed.draw_settings),  # (beside the inspector, not a tab of it)
        window("MTL text", "Bottom", ed.draw_text),
        window("Diagnostics", "Bottom", ed.draw_diagnostics),
    ]
    if register_tests is not None:
        rp.use_imgui_test_engine = True
        rp.callbacks.register_tests = lambda: register_tests(ed)
    hello_imgui.run(rp)
    if screenshot:
        img = hello_imgui.final_app_window_screenshot()
        _write_screenshot(screenshot, img)
    return ed


def _write_screenshot(path, img):
    import numpy as np

    from mtlstudio.images import write_image

    if img is None:
        raise RuntimeError("the window gave no screenshot")
    px = np.ascontiguousarray(img, np.uint8)
    if px.shape[-1] == 3:
        px = np.concatenate([px, np.full(px.shape[:2] + (1,), 255, np.uint8)], axis=-1)
    write_image(path, px)


__all__ = ["Editor", "run"]
