"""``mtlstudio edit``: the material editor (Dear ImGui through imgui-bundle, preview with moderngl).

``state.py`` holds the plain data and the edits; ``panels.py`` draws the panels from it (no GL);
``viewport.py`` is the GL side, made in ``post_init`` (the window's own context) and freed in
``before_exit``.  This module is the shell: the window and its docking layout; the menus and
shortcuts come from one table (``commands.py``), the questions are one value (``prompts.py``).
Every change shows in the next frame; a slider only changes uniforms, so dragging compiles nothing.
"""

from __future__ import annotations

import os

from mtlstudio import kinds
from mtlstudio.app import commands, panels, prompts
from mtlstudio.app.actions import FileActions
from mtlstudio.app.clipboard import ClipboardActions
from mtlstudio.app.fonts import Fonts
from mtlstudio.app.preview_window import PreviewWindowActions
from mtlstudio.app.prompts import DISCARD, EXIT, PATH, RELOAD, Prompt
from mtlstudio.app.state import AppState
from mtlstudio.app.uiscale import ScaleActions
from mtlstudio.app.window import ClickSettler


class Editor(FileActions, ClipboardActions, ScaleActions, PreviewWindowActions):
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
        self.prompt: Prompt | None = None  # the question open (prompts.py), if any
        self.hovered_slot = None  # the texture slot under the mouse (where a dropped image goes)
        self.title = None  # the window title shown (with * while there are unsaved edits)
        self.clicks = ClickSettler()  # clicks that come with the pointer's move (app/window.py)
        self.clip = None  # what was copied here (app/clipboard.py)
        self.hidden_panels: list[str] = []  # the panels the large preview hid (app/preview_window.py)
        self.detaching = None  # the frames at which the undocked preview is placed beside the window
        self.fonts = Fonts()  # system fonts for names in other scripts (app/fonts.py)
        self.ui_scale = None  # the UI scale shown (1.0 = 100 %); None until the window applies one
        self.want_scale = None  # a scale to apply before the next frame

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

        from mtlstudio.app import uiscale, window

        # keyboard navigation: Tab / arrows between fields, and Escape closes a colour picker (or
        # any popup that is not a question)
        imgui.get_io().config_flags |= imgui.ConfigFlags_.nav_enable_keyboard
        window.on_drop(self.dropped)
        self.want_scale = uiscale.chosen(uiscale.saved())  # (the remembered one, else the monitor's)
        self.clicks.install()  # a click that comes with the pointer's move reaches ImGui a frame later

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

    def before_frame(self):
        """Before ImGui's NewFrame: the clicks that waited for the pointer to arrive, a new UI scale."""
        if self.clicks.installed:
            self.clicks.before_frame()
        if self.want_scale is not None:
            self.apply_ui_scale(self.want_scale)
            self.want_scale = None
        if self.viewport is not None:
            self.fonts.before_frame()

    def shown_name(self, name: str) -> str:
        """A material name as the panels show it: in a system font where the editor's lacks its
        script, a character no font covers as its code (app/fonts.py)."""
        return self.fonts.text(name) if self.viewport is not None else name

    def before_exit(self):
        self.viewport = None

    def confirm_exit(self) -> bool:
        """Called when the window is asked to close: with unsaved changes, ask first (a modal)."""
        if self.state.dirty:
            self.prompt = Prompt(EXIT)
            return False
        return True

    def prompts(self):
        """The open question's modal (prompts.py)."""
        if self.viewport is not None:
            self.viewport.file_thumb_budget = 4  # (the browser's image thumbnails, four new a frame)
        prompts.draw(self)

    # -- what the prompts' buttons do ---------------------------------------------------------
    def close_prompt(self) -> None:
        self.prompt = None

    def quit_now(self) -> None:
        from imgui_bundle import hello_imgui

        hello_imgui.get_runner_params().app_shall_exit = True

    def save_and_quit(self) -> None:
        self.prompt = None
        if self.save():
            self.quit_now()
        elif self.prompt is not None and self.prompt.kind == PATH:  # untitled: quit once saved where asked
            self.prompt.quit_after = True

    def reload_dropping_edits(self) -> None:
        self.state.load()
        self.prompt = None

    def discard_and_go_on(self) -> None:
        then, self.prompt = self.prompt.then, None
        then()

    def save_and_go_on(self) -> None:
        """Save, then what was asked (Open, New): as quit offers, so does every action that would
        drop the edits; an untitled library asks where first, and goes on once saved there."""
        then, self.prompt = self.prompt.then, None
        if self.save():
            then()
        elif self.prompt is not None and self.prompt.kind == PATH:
            self.prompt.after = then

    def save(self, path: str | None = None) -> bool:
        """Save; an untitled library asks where first (False: not saved yet)."""
        from mtlstudio.app import recent
        from mtlstudio.app.state import NeedsPath

        try:
            self.state.save(path)
        except NeedsPath:
            self.cmd_save_as()
            return False
        except OSError as e:
            self.state.message = f"not saved: {e}"
            return False
        recent.add(self.state.library.path)
        return True

    def save_as(self, path: str) -> bool:
        return self.save(path)

    def ask_path(self, title: str, label: str, default: str, action, accept: tuple = (), must: str = "new") -> None:
        """Ask for a path in the browser's modal (``browser.py``: files of the kinds ``accept``
        listed; ``must``: "file", "new" or "folder"); ``action(path)`` runs on OK (True: done, the
        modal closes)."""
        self.prompt = Prompt(PATH, action, title, label, default, accept=tuple(accept), must=must)

    def pick_texture(self, key: str) -> None:
        """The texture browser for map ``key``: images listed with thumbnails, from the folder of
        the map's file (or the library's); the choice goes through ``assign_texture``."""
        tm = self.state.material.get(key) if self.state.material is not None else None
        start = os.path.dirname(os.path.join(self.state.folder, tm.path)) if tm is not None else self.state.folder
        start = start if os.path.isdir(start) else self.state.folder
        self.ask_path(f"Choose the {key} texture", f"An image for {key}:", start + os.sep,
                      lambda path: self.assign_texture(key, path), accept=(kinds.IMAGE,), must="file")

    def file_thumbnail(self, path: str, size: int) -> None:
        """A small picture of an image file (the browser's), or a blank of that size."""
        if self.viewport is not None:
            self.viewport.file_thumbnail(path, size)
        else:
            from imgui_bundle import imgui

            imgui.dummy(imgui.ImVec2(size, size))

    def discard_then(self, action) -> None:
        """Run ``action`` now, or after asking when the library has unsaved edits."""
        if self.state.dirty:
            self.prompt = Prompt(DISCARD, action)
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
        from mtlstudio.app import lights_panel

        lights_panel.draw_lights(self.state)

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

    # -- menus and keys: one table (commands.py) ------------------------------------------------
    def menus(self):
        commands.draw_menus(self)

    def shortcuts(self):
        commands.run_shortcuts(self)

    def has_file(self) -> bool:
        return self.state.library.path is not None

    def can_undo(self) -> bool:
        return bool(self.state.library.undo)

    def can_redo(self) -> bool:
        return bool(self.state.library.redo)

    def cmd_new(self):
        self.discard_then(self.new_library)

    def cmd_open(self):
        self.discard_then(lambda: self.ask_path("Open", "Open a library (.mtl) or a model (.obj):",
                                                self.state.folder + os.sep, self.open_file,
                                                accept=kinds.ACCEPTS["edit"], must="file"))

    def menu_recent(self):
        from imgui_bundle import imgui

        from mtlstudio.app import recent

        items = recent.load()
        if not items:
            imgui.menu_item("(none yet)", "", False, False)
        for p in items:
            if imgui.menu_item(p, "", False)[0]:
                self.discard_then(lambda p=p: self.open_file(p))

    def cmd_save_as(self):
        self.ask_path("Save as", "Save the library as:", self.state.suggested_path(), self.save_as,
                      accept=(kinds.MTL,))

    def cmd_reload(self):
        if self.state.dirty:
            self.prompt = Prompt(RELOAD)  # the same question as a change on disk
        else:
            self.state.load()

    def cmd_export_usd(self):
        self.ask_path("Export USD", "Write the USD file (.usda or .usdc):",
                      os.path.splitext(self.state.suggested_path())[0] + ".usda", self.export_usd_to,
                      accept=(kinds.USD,))

    def cmd_export_thumbnails(self):
        st = self.state
        self.ask_path("Export thumbnails", "Write a thumbnail per material into the folder:",
                      os.path.join(st.folder, "thumbs", os.path.splitext(st.title)[0]), self.thumbnails_to,
                      must="folder")

    def cmd_quit(self):
        if self.confirm_exit():
            self.quit_now()

    def has_material(self) -> bool:
        return self.state.material is not None

    def cmd_undo(self):
        self.state.do_undo()

    def cmd_redo(self):
        self.state.do_redo()

    def menu_windows(self):  # the panels, to show again one that was closed
        from imgui_bundle import hello_imgui, imgui

        for w in hello_imgui.get_runner_params().docking_params.dockable_windows:
            if imgui.menu_item(w.label, "", w.is_visible)[0]:
                w.is_visible = not w.is_visible

    def cmd_frame(self):
        self.state.frame()

    def after_frame(self):
        from imgui_bundle import hello_imgui

        import time

        now = time.perf_counter()
        if self.last_swap is not None:
            self.frame_times.append(now - self.last_swap)
        self.last_swap = now
        self.frame += 1
        self.place_detached()
        st = self.state
        if st.changed_on_disk():
            if st.dirty:
                self.prompt = Prompt(RELOAD)
                st.library.mtime = os.stat(st.library.path).st_mtime if os.path.exists(st.library.path) else 0.0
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


def run(path: str | None = None, *, screenshot: str | None = None, frames: int | None = None,
        size=(1280, 800), register_tests=None, seconds: float | None = None, up: str = "auto",
        mesh: str | None = None, idle_after: float = 3.0) -> Editor:
    """The editor window; ``frames`` / ``seconds``: close after that many frames / that long
    (benchmarks, screenshots; with ``seconds`` the window idles as an artist's would,
    ``idle_after`` seconds after the last event)."""
    from imgui_bundle import hello_imgui

    state = AppState.open(path)
    from mtlstudio.geometry.meshes import BUILTIN_MESHES

    if mesh in BUILTIN_MESHES:  # a built-in mesh (the shader ball...)
        state.view.mesh = mesh
        state.frame()
    elif mesh is not None:  # a model (an OBJ or a USD asset) to preview the library on
        state.show_model(mesh, up)
    elif up != "auto":
        state.view.up_axis = up.upper()
    ed = Editor(state, frames=frames if frames is not None else (3 if screenshot else None), screenshot=screenshot,
                seconds=seconds)
    rp = hello_imgui.RunnerParams()
    rp.app_window_params.window_title = f"mtlstudio - {state.title}"
    rp.app_window_params.window_geometry.size = size
    rp.imgui_window_params.default_imgui_window_type = \
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    rp.imgui_window_params.show_menu_bar = True
    # a panel dragged out of the window, or View > Preview in its own window, becomes a window of
    # its own (ImGui's multi-viewports: a second monitor for the preview)
    rp.imgui_window_params.enable_viewports = True
    # our menus, File first (hello_imgui's app and View menus would come before it); View is ours
    rp.imgui_window_params.show_menu_app = False
    rp.imgui_window_params.show_menu_view = False
    # a status bar: the file (with * while it has unsaved edits) and the last save / export /
    # reload message (they went to the Diagnostics tab, usually hidden)
    rp.imgui_window_params.show_status_bar = True
    rp.imgui_window_params.show_status_fps = False
    rp.callbacks.show_status = ed.status
    rp.ini_disable = True
    # idle: with no input the window redraws every two seconds (a frame's CPU cost on llvmpipe:
    # docs/benchmarks.md; the viewport only re-renders when something it shows changed); any input,
    # a drag included, wakes it at full rate
    rp.fps_idling.enable_idling = ed.frames is None and register_tests is None
    rp.fps_idling.fps_idle = 0.5
    rp.fps_idling.time_active_after_last_event = idle_after
    rp.callbacks.post_init = ed.post_init
    rp.callbacks.setup_imgui_style = ed.setup_style
    rp.callbacks.before_exit = ed.before_exit
    rp.callbacks.confirm_exit = ed.confirm_exit
    rp.callbacks.show_menus = ed.menus
    rp.callbacks.pre_new_frame, rp.callbacks.after_swap = ed.before_frame, ed.after_frame

    def window(label, dock, fn):
        w = hello_imgui.DockableWindow()
        w.label, w.dock_space_name, w.gui_function = label, dock, fn
        return w

    def viewport():
        ed.shortcuts()
        ed.prompts()
        ed.draw_viewport()

    rp.docking_params.docking_splits = _splits()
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


def _splits():
    """The docking layout: materials left, inspector right (render settings under it), text below."""
    from imgui_bundle import hello_imgui, imgui

    s = []
    for node, new, d, ratio in (("MainDockSpace", "Left", imgui.Dir.left, 0.18),
                                ("MainDockSpace", "Right", imgui.Dir.right, 0.42),
                                ("Right", "RightBottom", imgui.Dir.down, 0.30),
                                ("MainDockSpace", "Bottom", imgui.Dir.down, 0.25)):
        sp = hello_imgui.DockingSplit()
        sp.initial_dock, sp.new_dock, sp.direction, sp.ratio = node, new, d, ratio
        s.append(sp)
    return s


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
