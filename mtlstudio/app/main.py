"""``mtlstudio edit``: the material editor (Dear ImGui through imgui-bundle, preview with moderngl).

The panels are plain functions of the ``AppState`` (``state.py``); GL objects are made in
``post_init`` (the window's own context) and freed in ``before_exit``.  Every change shows in the
next frame; a slider only changes uniforms, so dragging compiles nothing.
"""

from __future__ import annotations

import os

from mtlstudio.render.scene import replace_settings
from mtlstudio.mtl.statements import BY_KEYWORD, ILLUM_MODELS
from mtlstudio.app.state import AppState

COLOURS = ("Ka", "Kd", "Ks", "Ke", "Tf")
SCALARS = (("Ns", 0.0, 10000.0, True), ("d", 0.0, 1.0, False), ("Ni", 1.0, 3.0, False), ("Pr", 0.0, 1.0, False),
           ("Pm", 0.0, 1.0, False), ("Pc", 0.0, 1.0, False), ("Pcr", 0.0, 1.0, False))
MAPS = ("map_Kd", "map_Ks", "map_Ka", "map_Ke", "map_Ns", "map_d", "norm", "bump")


class Editor:
    """The running editor: its state, the window's GL renderer and the frame counter."""

    def __init__(self, state: AppState, *, frames: int | None = None, screenshot: str | None = None):
        self.state = state
        self.frames = frames
        self.screenshot = screenshot
        self.frame = 0
        self.frame_times: list[float] = []  # seconds between swaps (benchmarks/bench_editor.py)
        self._last_swap = None
        self.renderer = None
        self.meshes = {}
        self.new_name = ""
        self.picking = None  # the map slot whose file is being chosen
        self.capture = False  # tests: read the preview's pixels at the next redraw
        self.captured = None
        self.asking_exit = False  # the unsaved-changes prompt is open
        self.asking_reload = False  # the file changed on disk while we have edits

    # -- lifetime -------------------------------------------------------------------------
    def post_init(self):
        import moderngl

        from mtlstudio.render.gpu import GLRenderer

        self.ctx = moderngl.create_context()  # the window's context
        self.renderer = GLRenderer(ctx=self.ctx)

    @staticmethod
    def setup_style():
        """The default theme, with window backgrounds drawn by the clear colour instead of by ImGui:
        on a software rasteriser, filling every docked window again costs more than the rest of
        the frame (36 ms against 11 ms per 1280 x 800 frame on llvmpipe, measured)."""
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
        self.renderer = None

    def confirm_exit(self) -> bool:
        """Called when the window is asked to close: with unsaved changes, ask first (a modal)."""
        if self.state.dirty:
            self.asking_exit = True
            return False
        return True

    def prompts(self):
        """The modal questions: unsaved changes on exit, a file changed on disk under our edits."""
        from imgui_bundle import hello_imgui, imgui

        st = self.state
        if self.asking_exit:
            imgui.open_popup("Unsaved changes")
        if imgui.begin_popup_modal("Unsaved changes", None, imgui.WindowFlags_.always_auto_resize)[0]:
            imgui.text(f"{os.path.basename(st.path)} has unsaved changes.")
            if imgui.button("Save and quit"):
                st.save()
                hello_imgui.get_runner_params().app_shall_exit = True
            imgui.same_line()
            if imgui.button("Quit without saving"):
                hello_imgui.get_runner_params().app_shall_exit = True
            imgui.same_line()
            if imgui.button("Cancel"):
                self.asking_exit = False
                imgui.close_current_popup()
            imgui.end_popup()
        if self.asking_reload:
            imgui.open_popup("Changed on disk")
        if imgui.begin_popup_modal("Changed on disk", None, imgui.WindowFlags_.always_auto_resize)[0]:
            imgui.text(f"{os.path.basename(st.path)} changed on disk, and you have edits.")
            if imgui.button("Reload (drop my edits)"):
                st.load()
                self.asking_reload = False
                imgui.close_current_popup()
            imgui.same_line()
            if imgui.button("Keep my edits"):
                self.asking_reload = False
                imgui.close_current_popup()
            imgui.end_popup()

    # -- the frame ----------------------------------------------------------------------
    def draw_viewport(self):
        from imgui_bundle import imgui

        st = self.state
        if self.renderer is None or st.material is None:
            imgui.text("no material")
            return
        from mtlstudio.render.pipeline import prepare_material, prepare_scene
        from mtlstudio.render.scene import Scene
        from mtlstudio.render.textures import TextureLoader
        from mtlstudio.mtl.resolver import FileResolver

        avail = imgui.get_content_region_avail()
        size = int(max(64, min(avail.x, avail.y - 30, 1024)))
        if getattr(self, "_loader_path", None) != st.path:  # textures relative to the library's folder
            self._loader = TextureLoader(FileResolver(os.path.dirname(os.path.abspath(st.path))))
            self._loader_path = st.path
        pm = prepare_material(st.material)[0]
        scene = prepare_scene(Scene(tuple(st.lights), st.ambient, st.camera()))[0]
        if st.split:  # the same material under both specular models, side by side
            size = int(max(64, min(avail.x / 2 - 8, avail.y - 30, 1024)))
        settings = replace_settings(st.settings, size=size)
        models = (("blinn-phong", "phong") if st.split else (st.settings.model,))
        # draw again only when something the picture depends on changed (the same frame it changes)
        on_model = st.model is not None and st.mesh == st.model
        model_parts = st.model_parts(self._model(st.model)) if on_model else None
        shown_lines = tuple(ln.raw for ln in st.material.lines) + (st.material.head.raw,)
        if model_parts is not None and st.own_materials:  # every part's material can change (undo, reload)
            shown_lines = tuple(ln.raw for m in st.materials for ln in m.lines)
        key = (shown_lines, tuple(st.lights), st.ambient, settings, scene.camera, st.mesh, st.own_materials,
               models)
        changed = key != getattr(self, "_last_key", None)
        self._last_key = key
        # While something changes frame after frame (a slider or the camera being dragged) the
        # preview is drawn at half resolution, then once at full resolution when it settles.
        dragging = changed and getattr(self, "_changed_last_frame", False)
        self._changed_last_frame = changed
        redraw = changed or getattr(self, "_low_res", False)
        self._low_res = dragging
        if dragging:
            settings = replace_settings(settings, size=max(64, size // 2))
        mesh = None if model_parts is not None else self._mesh(st.mesh, settings.size)
        shown_by_panel = self.__dict__.setdefault("_shown", {})
        for k, model in enumerate(models):
            if k:
                imgui.same_line()
            if redraw:
                if model_parts is not None:
                    self.renderer.render_parts(model_parts, scene, replace_settings(settings, model=model),
                                               self._loader, read=False)
                else:
                    self.renderer.render(pm, scene, mesh, replace_settings(settings, model=model), self._loader,
                                         read=False)
                # two panels need a copy each (the renderer reuses its target); one shows it as is
                tex = self.renderer.display_texture()
                shown_by_panel[k] = self._panel_texture(k, tex) if len(models) > 1 else tex
            shown = shown_by_panel[k]
            if self.capture and k == 0:  # a test asked for the preview's pixels (read here, on the GL thread)
                self.captured = self.renderer.read_display() if redraw else self.captured
                self.capture = self.captured is None
            self.ctx.screen.use()  # give the window's framebuffer back to ImGui
            imgui.image(imgui.ImTextureRef(shown.glo), imgui.ImVec2(size, size), imgui.ImVec2(0, 1),
                        imgui.ImVec2(1, 0))
        if imgui.is_item_hovered():
            io = imgui.get_io()
            if imgui.is_mouse_dragging(0):
                st.yaw -= io.mouse_delta.x * 0.5
                st.pitch = max(-89.0, min(89.0, st.pitch + io.mouse_delta.y * 0.5))
            if io.mouse_wheel:
                st.distance = max(1.2, min(20.0, st.distance * (0.9 if io.mouse_wheel > 0 else 1.1)))
        imgui.text(f"{pm.name}  |  features: {len(self.renderer.features_for(pm, scene, settings))}  |  "
                   f"programs compiled: {self.renderer.programs.compiles}")

    def _mesh(self, name: str, size: int):
        """The viewport's mesh; the sphere with only the segments this size needs (a quarter-pixel
        outline), so a half-resolution frame while dragging also draws fewer triangles."""
        from mtlstudio.geometry.model import get_mesh

        if name == "sphere":
            from mtlstudio.geometry.meshes import sphere_segments, thumbnail_sphere

            key = ("sphere", sphere_segments(size))
            if key not in self.meshes:
                self.meshes[key] = thumbnail_sphere(size)
            return self.meshes[key]
        if name not in self.meshes:
            self.meshes[name] = get_mesh(name)
        return self.meshes[name]

    def _model(self, path: str):
        """The OBJ's parts ``[(usemtl name, Mesh)]``, fitted to the unit sphere (read once)."""
        from mtlstudio.geometry.model import load_model

        key = ("model", path)
        if key not in self.meshes:
            self.meshes[key] = load_model(path).parts
        return self.meshes[key]

    def _panel_texture(self, k, tex):
        """Copy the encoded preview into this panel's own texture (so two panels can differ)."""
        cache = self.__dict__.setdefault("_panels", {})
        hit = cache.get(k)
        if hit is None or hit[0].size != tex.size:
            t = self.ctx.texture(tex.size, 4)
            hit = cache[k] = (t, self.ctx.framebuffer(t))
        src = self.renderer.encoded_framebuffer(tex.size)
        self.ctx.copy_framebuffer(hit[1], src)
        self.ctx.screen.use()
        return hit[0]

    def draw_materials(self):
        from imgui_bundle import imgui

        st = self.state
        _, st.search = imgui.input_text("search", st.search)
        for i in st.visible():
            m = st.materials[i]
            if imgui.selectable(f"{m.display_name}##{i}", i == st.selected)[0]:
                st.selected = i
        imgui.separator()
        _, self.new_name = imgui.input_text("name", self.new_name)
        if imgui.button("add") and self.new_name.strip():
            st.add_material(self.new_name.strip())
        imgui.same_line()
        if imgui.button("duplicate") and self.new_name.strip():
            st.duplicate(self.new_name.strip())
        imgui.same_line()
        if imgui.button("rename") and self.new_name.strip():
            st.rename(self.new_name.strip())
        imgui.same_line()
        if imgui.button("delete"):
            st.delete()

    def draw_inspector(self):
        from imgui_bundle import imgui

        st = self.state
        mat = st.material
        if mat is None:
            return
        imgui.text(mat.display_name)
        for key in COLOURS:
            v = mat.get(key)
            rgb = list(v.rgb) if v is not None else list(BY_KEYWORD[key].default)
            changed, rgb = imgui.color_edit3(f"{key}  {BY_KEYWORD[key].label}", rgb, imgui.ColorEditFlags_.float)
            if imgui.is_item_activated():
                st.snapshot()
            if changed:
                st.set_value(key, tuple(_f32(c) for c in rgb), snapshot=False)
        for key, lo, hi, log in SCALARS:
            v = mat.get(key)
            x = v.factor if hasattr(v, "factor") else (v if v is not None else BY_KEYWORD[key].default)
            flags = imgui.SliderFlags_.logarithmic if log else 0
            changed, x = imgui.slider_float(f"{key}  {BY_KEYWORD[key].label}", float(x), lo, hi, "%.4g", flags)
            if imgui.is_item_activated():
                st.snapshot()
            if changed:
                st.set_value(key, _f32(x), snapshot=False)
        illum = mat.get("illum")
        illum = 2 if illum is None else illum
        items = [f"{k}: {v}" for k, v in ILLUM_MODELS.items()]
        changed, idx = imgui.combo("illum", min(max(illum, 0), 10), items)
        if changed:
            st.set_value("illum", idx)
        imgui.separator()
        for key in MAPS:
            self.texture_slot(key, mat)
        self.file_picker()

    def texture_slot(self, key, mat):
        """One map: its value text (options and file), a file picker, -s / -o / -bm / -clamp, a thumbnail."""
        from imgui_bundle import imgui

        st = self.state
        tm = mat.get(key)
        imgui.push_id(key)
        text = "" if tm is None else _map_text(key, mat)
        changed, text = imgui.input_text("##text", text, imgui.InputTextFlags_.enter_returns_true)
        if changed:
            if text.strip():
                st.set_text(key, text.strip())
            else:
                st.remove(key)
        imgui.same_line()
        if imgui.small_button("..."):
            self.picking = key
        imgui.same_line()
        imgui.text(key)
        if tm is not None:
            s, o = tm.option("s"), tm.option("o")
            c1, s2 = imgui.input_float2("-s", [s[0], s[1]])
            c2, o2 = imgui.input_float2("-o", [o[0], o[1]])
            c3, clamp = imgui.checkbox("-clamp", bool(tm.option("clamp")))
            c4, bm = (False, tm.option("bm"))
            if key in ("bump", "norm"):
                imgui.same_line()
                imgui.set_next_item_width(80)
                c4, bm = imgui.input_float("-bm", float(tm.option("bm")))
            changes = {}
            if c1:
                changes["s"] = (_f32(s2[0]), _f32(s2[1]), s[2])
            if c2:
                changes["o"] = (_f32(o2[0]), _f32(o2[1]), o[2])
            if c3:
                changes["clamp"] = clamp
            if c4:
                changes["bm"] = _f32(bm)
            if changes:
                st.set_value(key, tm.with_options(**changes))
            self.texture_thumbnail(key, tm)
        imgui.pop_id()

    def texture_thumbnail(self, key, tm):
        from imgui_bundle import imgui

        from mtlstudio.render.material import MapSlot

        slot = MapSlot(key, tm.path, BY_KEYWORD[key].colorspace == "srgb")
        image, warning = self._loader.load(slot)
        if warning:
            imgui.text_colored(imgui.ImVec4(1, 0.6, 0.3, 1), warning)
            return
        tex = self.renderer.texture(image, False, False, "bilinear")  # raw texels, as the file holds them
        self.ctx.screen.use()
        imgui.image(imgui.ImTextureRef(tex.glo), imgui.ImVec2(64, 64), imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))

    def file_picker(self):
        """A small file browser (images under the library's folder) for the slot being picked."""
        from imgui_bundle import imgui

        st = self.state
        if self.picking:
            imgui.open_popup("Choose a texture")
        if imgui.begin_popup_modal("Choose a texture", None, imgui.WindowFlags_.always_auto_resize)[0]:
            folder = os.path.dirname(os.path.abspath(st.path))
            for rel in _images_under(folder):
                if imgui.selectable(rel, False)[0]:
                    tm = st.material.get(self.picking)
                    if tm is not None:
                        st.set_value(self.picking, type(tm)(rel, tm.options))
                    else:
                        st.set_text(self.picking, rel)
                    self.picking = None
                    imgui.close_current_popup()
            if imgui.button("Cancel"):
                self.picking = None
                imgui.close_current_popup()
            imgui.end_popup()

    def draw_lights(self):
        from imgui_bundle import imgui

        st = self.state
        changed, amb = imgui.color_edit3("ambient", list(st.ambient), imgui.ColorEditFlags_.float)
        if imgui.is_item_activated():
            st.snapshot()
        if changed:
            st.ambient = tuple(_f32(a) for a in amb)
        for kind in ("directional", "point", "spot"):
            if imgui.button(f"+ {kind}"):
                st.add_light(kind)
            imgui.same_line()
        imgui.new_line()
        for i, lt in enumerate(list(st.lights)):
            imgui.push_id(i)
            imgui.text(f"{i}: {lt.type}")
            imgui.same_line()
            if imgui.small_button("remove"):
                st.remove_light(i)
                imgui.pop_id()
                break
            activated = False
            kw = {}
            c, v = imgui.slider_float3("direction" if lt.type == "directional" else "position", list(lt.vector),
                                       -5.0, 5.0)
            activated |= imgui.is_item_activated()
            if c:
                kw["vector"] = tuple(v)
            c, col = imgui.color_edit3("colour", list(lt.color), imgui.ColorEditFlags_.float)
            activated |= imgui.is_item_activated()
            if c:
                kw["color"] = tuple(col)
            c, d = imgui.slider_float("Id", lt.diffuse, 0.0, 4.0)
            activated |= imgui.is_item_activated()
            if c:
                kw["diffuse"] = d
            c, s = imgui.slider_float("Is", lt.specular, 0.0, 4.0)
            activated |= imgui.is_item_activated()
            if c:
                kw["specular"] = s
            if lt.type != "directional":
                c, att = imgui.slider_float3("kc kl kq", list(lt.attenuation), 0.0, 2.0)
                activated |= imgui.is_item_activated()
                if c:
                    kw["attenuation"] = tuple(att)
            if lt.type == "spot":
                c, dv = imgui.slider_float3("spot direction", list(lt.spot_dir), -1.0, 1.0)
                activated |= imgui.is_item_activated()
                if c:
                    kw["spot_dir"] = tuple(dv)
                c, cone = imgui.slider_float2("inner outer", [lt.inner_deg, lt.outer_deg], 0.0, 90.0)
                activated |= imgui.is_item_activated()
                if c:
                    kw["inner_deg"], kw["outer_deg"] = cone
            if activated:
                st.snapshot()
            if kw:
                from dataclasses import replace

                st.set_light(i, replace(lt, **kw))
            imgui.pop_id()

    def draw_settings(self):
        from imgui_bundle import imgui

        st = self.state
        models = ["blinn-phong", "phong"]
        c, i = imgui.combo("specular model", models.index(st.settings.model), models)
        if c:
            st.settings = replace_settings(st.settings, model=models[i])
        shadings = ["phong", "gouraud", "flat"]
        c, i = imgui.combo("shading", shadings.index(st.settings.shading), shadings)
        if c:
            st.settings = replace_settings(st.settings, shading=shadings[i])
        samples = [1, 2, 4, 8]
        c, i = imgui.combo("MSAA", samples.index(st.settings.msaa), [str(s) for s in samples])
        if c:
            st.settings = replace_settings(st.settings, msaa=samples[i])
        _, st.split = imgui.checkbox("compare Blinn-Phong | Phong", st.split)
        meshes = ["sphere", "cube", "plane"] + ([st.model] if st.model else [])
        labels = meshes[:3] + ([os.path.basename(st.model)] if st.model else [])
        c, i = imgui.combo("mesh", meshes.index(st.mesh) if st.mesh in meshes else 0, labels)
        if c:
            st.mesh = meshes[i]
        if st.model and st.mesh == st.model:
            _, st.own_materials = imgui.checkbox("each part with its own material", st.own_materials)

    def draw_text(self):
        from imgui_bundle import imgui

        imgui.text_unformatted(self.state.material_text())

    def draw_diagnostics(self):
        from imgui_bundle import imgui

        st = self.state
        heads = [m.line for m in st.materials]
        for k, d in enumerate(st.diagnostics()):
            if imgui.selectable(f"{d.line}:{d.col}: {d.severity}: {d.message} [{d.code}]##{k}", False)[0]:
                owners = [i for i, line in enumerate(heads) if line <= d.line]
                if owners:
                    st.selected = owners[-1]
        if st.message:
            imgui.text_colored(imgui.ImVec4(1, 0.8, 0.3, 1), st.message)

    def menus(self):
        from imgui_bundle import imgui

        st = self.state
        if imgui.begin_menu("File"):
            if imgui.menu_item("Save", "Ctrl+S", False)[0]:
                st.save()
            if imgui.menu_item("Reload", "", False)[0]:
                if st.dirty:
                    self.asking_reload = True  # the same question as a change on disk
                else:
                    st.load()
            if imgui.menu_item("Export USD (usda next to the file)", "", False)[0]:
                self.export_usd()
            if imgui.menu_item("Render thumbnails (next to the file)", "", False)[0]:
                self.thumbnails()
            if imgui.menu_item("Quit", "", False)[0] and self.confirm_exit():
                from imgui_bundle import hello_imgui

                hello_imgui.get_runner_params().app_shall_exit = True
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            if imgui.menu_item("Undo", "Ctrl+Z", False, bool(st.undo))[0]:
                st.do_undo()
            if imgui.menu_item("Redo", "Ctrl+Y", False, bool(st.redo))[0]:
                st.do_redo()
            imgui.end_menu()

    def export_usd(self):
        from mtlstudio.usd.export import convert_document

        st = self.state
        out = os.path.splitext(st.path)[0] + ".usda"
        convert_document(st.doc, st.path, out)
        st.message = f"exported {os.path.basename(out)}"

    def thumbnails(self):
        from mtlstudio.batch.thumbs import Options, run_batch

        st = self.state
        if st.dirty:
            st.save()
        out = os.path.join(os.path.dirname(os.path.abspath(st.path)), "thumbs")
        run_batch([st.path], out, Options(), 1, out=open(os.devnull, "w"), err=open(os.devnull, "w"))
        st.message = f"thumbnails in {out}"

    def shortcuts(self):
        from imgui_bundle import imgui

        st = self.state
        ctrl = imgui.Key.mod_ctrl
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.s):
            st.save()
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.z):
            st.do_undo()
        if imgui.is_key_chord_pressed(ctrl | imgui.Key.y):
            st.do_redo()

    def after_frame(self):
        from imgui_bundle import hello_imgui

        import time

        now = time.perf_counter()
        if self._last_swap is not None:
            self.frame_times.append(now - self._last_swap)
        self._last_swap = now
        self.frame += 1
        st = self.state
        if st.changed_on_disk():
            if st.dirty:
                self.asking_reload = True
                st.mtime = os.stat(st.path).st_mtime
            else:
                st.load()
                st.message = "reloaded: the file changed on disk"
        if self.frames is not None and self.frame >= self.frames:
            hello_imgui.get_runner_params().app_shall_exit = True


_IMAGES = (".png", ".jpg", ".jpeg", ".tga", ".tif", ".tiff", ".exr", ".bmp", ".hdr", ".dds")


def _images_under(folder: str, limit: int = 500) -> list[str]:
    """Image files under ``folder`` (relative, with /), for the texture picker."""
    out = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for f in sorted(files):
            if f.lower().endswith(_IMAGES):
                out.append(os.path.relpath(os.path.join(root, f), folder).replace(os.sep, "/"))
                if len(out) >= limit:
                    return out
    return out


def _f32(x) -> float:
    """ImGui edits in float32: keep the shortest decimal that float32 value stands for (0.9, not
    0.8999999761581421), so the saved file reads as the artist typed or dragged it."""
    import numpy as np

    return float(str(np.float32(x)))


def _map_text(key, mat) -> str:
    from mtlstudio.mtl.values import render_value

    return render_value(BY_KEYWORD[key], mat.get(key))


def run(path: str | None = None, *, screenshot: str | None = None, frames: int | None = None,
        size=(1280, 800), register_tests=None) -> Editor:
    from imgui_bundle import hello_imgui, imgui

    state = AppState.open(path)
    ed = Editor(state, frames=frames if frames is not None else (3 if screenshot else None), screenshot=screenshot)
    rp = hello_imgui.RunnerParams()
    rp.app_window_params.window_title = f"mtlstudio - {os.path.basename(state.path)}"
    rp.app_window_params.window_geometry.size = size
    rp.imgui_window_params.default_imgui_window_type = \
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    rp.imgui_window_params.show_menu_bar = True
    rp.ini_disable = True
    rp.fps_idling.enable_idling = False
    rp.callbacks.post_init = ed.post_init
    rp.callbacks.setup_imgui_style = ed.setup_style
    rp.callbacks.before_exit = ed.before_exit
    rp.callbacks.confirm_exit = ed.confirm_exit
    rp.callbacks.show_menus = ed.menus
    rp.callbacks.pre_new_frame = lambda: None
    rp.callbacks.after_swap = ed.after_frame

    def splits():
        s = []
        for node, new, d, ratio in (("MainDockSpace", "Left", imgui.Dir.left, 0.22),
                                    ("MainDockSpace", "Right", imgui.Dir.right, 0.34),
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
        window("Render settings", "Right", ed.draw_settings),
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
