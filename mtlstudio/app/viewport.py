"""The editor's viewport: the GL side of the window (the preview renderer in the window's own
context, the meshes it draws, the textures it shows).

The picture is drawn again only when something it depends on changed, the same frame it
changes; while something changes frame after frame (a slider or the camera being dragged) it is
drawn at half resolution, then once at full resolution when it settles.  ``frame()`` gives the
last frame's pixels (tests, screenshots) through a public call, never the renderer's insides.
"""

from __future__ import annotations

from mtlstudio.app.models import materials_for
from mtlstudio.app.state import AppState
from mtlstudio.preview.pipeline import USD_MODEL
from mtlstudio.preview.scene import replace_settings

THUMB_SIZE = 40  # the material list's previews, in pixels (drawn at 20)
#: a material being edited (a slider dragged) has its list preview drawn again at most this often,
#: in seconds: the big preview follows every frame, the small one catches up once the edit settles
THUMB_EVERY = 0.25
MODEL_LABELS = {"blinn-phong": "Blinn-Phong", "phong": "Phong", USD_MODEL: "UsdPreviewSurface (the USD)"}


class Viewport:
    """The preview of the selected material (or the OBJ with its materials), and texture thumbnails."""

    def __init__(self, ctx):
        from mtlstudio.preview.gpu import GLRenderer

        self.ctx = ctx
        self.renderer = GLRenderer(ctx=ctx)
        self.meshes: dict = {}
        self.loader = None
        self.loader_path = None
        self.last_key = None  # what the shown picture was drawn from
        self.changed_last_frame = False
        self.low_res = False
        self.shown: dict = {}  # panel -> the texture it shows
        self.panels: dict = {}  # panel -> (texture, framebuffer) of its own copy
        self.capture = False  # read the preview's pixels at the next redraw
        self.captured = None
        self.surface_key = None  # the material lines the UsdPreviewSurface inputs were made from
        self.surface = None
        self.scratch = None  # where the USD export bakes textures for the UsdPreviewSurface view
        self.surface_loader = None
        self.thumbs: dict = {}  # material index -> (what it was drawn from, texture, framebuffer, when)
        self.thumb_budget = 0  # thumbnails this frame may still render (the list fills in over frames)
        self.file_thumbs: dict = {}  # image path -> texture (False: unreadable), the file browser's
        self.file_thumb_budget = 0
        self.dragging_light = None  # (light, panel) whose handle is being dragged in the picture
        self.picture = None  # (x, y, size) of the first picture on the screen, as last drawn
        self.pressed_at = None  # (x, y, panel x, panel y) of a press on the model (a click picks, a drag orbits)

    def invalidate(self) -> None:
        """Draw again at the next frame."""
        self.last_key = None

    def request_frame(self) -> None:
        """Ask for the pixels of the next drawn frame (they land in ``captured``)."""
        self.captured, self.capture = None, True
        self.invalidate()

    def textures_for(self, folder: str, outside: bool = False):
        """The texture loader of the library's folder (texture names are relative to it; files
        outside it read where the library is switched to: ``app/outside.py``)."""
        from mtlstudio.mtl.resolver import FileResolver
        from mtlstudio.preview.textures import TextureLoader

        if self.loader_path != (folder, outside):
            self.loader = TextureLoader(FileResolver(folder, allow_outside=outside))
            self.loader_path = (folder, outside)
        return self.loader

    def file_thumbnail(self, path: str, size: int) -> None:
        """A picture of an image file for the file browser (reduced as it is read; at most
        ``file_thumb_budget`` new files read a frame, which the editor sets each frame, so a folder
        of large images fills in over frames), or a blank square while it waits or cannot be read."""
        from imgui_bundle import imgui

        from mtlstudio.images import read_image

        hit = self.file_thumbs.get(path)
        if hit is None and self.file_thumb_budget > 0:
            self.file_thumb_budget -= 1
            try:
                hit = self.renderer.texture(read_image(path, max_size=2 * size), False, False, "bilinear")
            except Exception:  # (OIIO raises various things for broken files: no picture)
                hit = False
            if len(self.file_thumbs) > 512:
                self.file_thumbs.clear()
            self.file_thumbs[path] = hit
        if hit:
            self.ctx.screen.use()
            imgui.image(imgui.ImTextureRef(hit.glo), imgui.ImVec2(size, size), imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))
        else:
            imgui.dummy(imgui.ImVec2(size, size))

    def draw(self, state: AppState) -> None:
        from imgui_bundle import imgui

        from mtlstudio.preview.pipeline import prepare_material, prepare_scene
        from mtlstudio.preview.scene import Scene

        if state.material is None:
            imgui.text("no material")
            return
        avail = imgui.get_content_region_avail()
        models = ("blinn-phong", state.view.compare_with) if state.view.split else (state.view.settings.model,)
        per_row = 2 if state.view.split else 1  # the same material under both models, side by side
        size = int(max(64, min(avail.x / per_row - (8 if state.view.split else 0), avail.y - 30, 1024)))
        loader = self.textures_for(state.folder, state.read_outside)
        pm = prepare_material(state.material)[0]
        from mtlstudio.preview.environment import environment_of

        view = state.view
        env = environment_of(view.env, view.env_rotate, view.env_intensity)
        scene = prepare_scene(Scene(state.scene_lights(), view.ambient, state.camera(), environment=env))[0]
        behind = "env" if view.background == "environment" and env is not None else None  # (its own sky)
        settings = replace_settings(state.view.settings, size=size, background=behind)
        on_model = state.view.model is not None and state.view.mesh == state.view.model
        model_parts = materials_for(state, self.model(state.view.model, state.view.up_axis)) if on_model else None
        redraw, settings = self._redraw(state, model_parts, settings, scene, models)
        mesh = None if model_parts is not None else self.mesh(state.view.mesh, settings.size)
        for k, model in enumerate(models):
            if k:
                imgui.same_line()
            if redraw:
                s = replace_settings(settings, model=model)
                if model == USD_MODEL:  # (an OBJ model too: the selected material on its mesh)
                    surf, surf_loader = self.surface_of(state)
                    self.renderer.render(surf, scene, mesh or self.mesh("sphere", settings.size), s, surf_loader,
                                         read=False)
                elif model_parts is not None:
                    self.renderer.render_parts(model_parts, scene, s, loader, read=False)
                else:
                    self.renderer.render(pm, scene, mesh, s, loader, read=False)
                # two panels need a copy each (the renderer reuses its target); one shows it as is
                tex = self.renderer.display_texture()
                self.shown[k] = self.panel_texture(k, tex) if len(models) > 1 else tex
            if self.capture and k == 0:  # the pixels asked for (read here, on the GL thread)
                self.captured = self.renderer.read_display() if redraw else self.captured
                self.capture = self.captured is None
            self.ctx.screen.use()  # give the window's framebuffer back to ImGui
            pos = imgui.get_cursor_screen_pos()
            if k == 0:
                self.picture = (pos.x, pos.y, size)  # (where the picture is: tests, picking)
            draw_background(imgui.get_window_draw_list(), pos, size, state.view.background)
            imgui.image(imgui.ImTextureRef(self.shown[k].glo), imgui.ImVec2(size, size), imgui.ImVec2(0, 1),
                        imgui.ImVec2(1, 0))
            if state.view.show_lights:
                hot = self._drag_light(state, scene, pos, size, k)
                draw_lights(imgui.get_window_draw_list(), pos, size, scene, hot)
            if model_parts is not None and model != USD_MODEL:  # (a click on a part selects its material)
                self._pick(state, scene, pos, size)
            if len(models) > 1:  # each half says which model it shows
                imgui.get_window_draw_list().add_text(imgui.ImVec2(pos.x + 6, pos.y + 4), 0xFFFFFFFF,
                                                      MODEL_LABELS[model])
        if self.dragging_light is None:
            self._orbit(state)
        imgui.text(f"{pm.name}  |  features: {len(self.renderer.features_for(pm, scene, settings))}  |  "
                   f"programs compiled: {self.renderer.programs.compiles}")
        imgui.push_text_wrap_pos(0.0)  # (a long note wraps: never cut off at the panel's edge)
        for note in pm.notes:  # what would make this picture mislead (Ns 0, an invisible material...)
            imgui.text_colored(imgui.ImVec4(1.0, 0.75, 0.3, 1.0), note)
        imgui.pop_text_wrap_pos()

    def surface_of(self, state):
        """The selected material's UsdPreviewSurface inputs, through the USD export (made again
        only when its lines change; each export in a folder of its own, so a texture baked again
        is read again), and the loader for their textures."""
        import tempfile

        from mtlstudio.mtl.resolver import FileResolver
        from mtlstudio.preview.textures import TextureLoader
        from mtlstudio.usd.look import surface_of_material

        key = (state.folder, tuple(ln.raw for ln in state.material.lines), state.material.head.raw, state.read_outside)
        if key != self.surface_key:
            if self.scratch is None:
                self.scratch = tempfile.TemporaryDirectory(prefix="mtlstudio-editor-")
            out = tempfile.mkdtemp(dir=self.scratch.name)
            self.surface = surface_of_material(state.material, state.folder, out, allow_outside=state.read_outside)
            self.surface_key = key
            if self.surface_loader is None or self.surface_loader.resolver.root != state.folder:
                self.surface_loader = TextureLoader(FileResolver(state.folder, allow_outside=True))
        return self.surface, self.surface_loader

    def _redraw(self, state, model_parts, settings, scene, models):
        """``(draw again?, settings)``: the settings at half size while something is being dragged."""
        shown_lines = tuple(ln.raw for ln in state.material.lines) + (state.material.head.raw,)
        if model_parts is not None and state.view.own_materials:  # every part's material can change (undo, reload)
            shown_lines = tuple(ln.raw for m in state.materials for ln in m.lines)
        key = (shown_lines, tuple(state.view.lights), state.view.ambient,
               (state.view.env, state.view.env_rotate, state.view.env_intensity), settings, scene.camera, state.view.mesh,
               state.view.own_materials, models, state.view.up_axis, state.view.highlight, state.selected)
        changed = key != self.last_key
        self.last_key = key
        dragging = changed and self.changed_last_frame
        self.changed_last_frame = changed
        redraw = changed or self.low_res or any(k not in self.shown for k in range(len(models)))
        self.low_res = dragging
        if dragging:
            settings = replace_settings(settings, size=max(64, settings.size // 2))
        return redraw, settings

    def _pick(self, state, scene, pos, size: int) -> None:
        """A click (press and release without moving) on the model selects the material of the
        part under the pointer (``app/picking.py``); a drag orbits, as before."""
        from imgui_bundle import imgui

        from mtlstudio.app.picking import part_under

        io = imgui.get_io()
        if imgui.is_item_hovered() and imgui.is_mouse_clicked(0) and self.dragging_light is None:
            self.pressed_at = (io.mouse_pos.x, io.mouse_pos.y, pos.x, pos.y)  # (and the panel pressed in)
        if self.pressed_at is None or self.pressed_at[2:] != (pos.x, pos.y) or not imgui.is_mouse_released(0):
            return
        (x0, y0, _, _), self.pressed_at = self.pressed_at, None
        if abs(io.mouse_pos.x - x0) > 3 or abs(io.mouse_pos.y - y0) > 3:
            return  # (it was a drag: the orbit)
        parts = self.model(state.view.model, state.view.up_axis)
        i = part_under(parts, scene.camera, size, x0 - pos.x, y0 - pos.y)
        if i is None:
            return
        name = parts[i][0]
        index = next((k for k, m in enumerate(state.materials) if m.name == name), None)
        if index is None:
            state.message = f"that part's material '{name}' is not in the library" if name else \
                "that part has no material (usemtl)"
            return
        state.selected = index
        state.message = f"selected {state.materials[index].display_name} (clicked on the model)"

    def _drag_light(self, state, scene, pos, size: int, panel: int = 0):
        """A light's handle under the pointer picked up and dragged (one undo step a drag) in this
        panel (a split view has two); the light being dragged or hovered (its handle drawn
        ringed), or None."""
        from imgui_bundle import imgui

        from mtlstudio.app.light_handles import moved_to, orbit_rotation, picked, turned

        io = imgui.get_io()
        x, y = io.mouse_pos.x - pos.x, io.mouse_pos.y - pos.y
        lights = state.scene_lights()
        if self.dragging_light is None:
            hot = picked(lights, scene.camera, size, x, y) if imgui.is_item_hovered() else None
            if hot is not None:
                imgui.set_mouse_cursor(imgui.MouseCursor_.hand)
                if imgui.is_mouse_clicked(0):
                    state.snapshot()
                    self.dragging_light = (hot, panel)
            return hot
        i, where = self.dragging_light
        if where != panel:
            return i
        if not imgui.is_mouse_down(0) or i >= len(lights):
            self.dragging_light = None
            return None
        moved = moved_to(lights[i], scene.camera, size, x, y)
        if state.view.lights_follow:  # (back into the rig's own frame)
            moved = turned(moved, orbit_rotation(state.view.yaw, state.view.pitch).T)
        if moved != state.view.lights[i]:
            state.set_light(i, moved)
        return i

    @staticmethod
    def _orbit(state: AppState) -> None:
        """Drag to orbit, wheel to zoom, over the picture."""
        from imgui_bundle import imgui

        if not imgui.is_item_hovered():
            return
        io = imgui.get_io()
        if imgui.is_mouse_dragging(0):
            state.view.yaw -= io.mouse_delta.x * 0.5
            state.view.pitch = max(-89.0, min(89.0, state.view.pitch + io.mouse_delta.y * 0.5))
        if io.mouse_wheel:
            state.view.distance = max(1.2, min(20.0, state.view.distance * (0.9 if io.mouse_wheel > 0 else 1.1)))

    def mesh(self, name: str, size: int):
        """The viewport's mesh; the sphere with only the segments this size needs (a quarter-pixel
        outline), so a half-resolution frame while dragging also draws fewer triangles."""
        from mtlstudio.geometry.meshes import sphere_segments, thumbnail_sphere
        from mtlstudio.geometry.model import get_mesh

        if name == "sphere":
            key = ("sphere", sphere_segments(size))
            if key not in self.meshes:
                self.meshes[key] = thumbnail_sphere(size)
            return self.meshes[key]
        if name not in self.meshes:
            self.meshes[name] = get_mesh(name)
        return self.meshes[name]

    @staticmethod
    def model(path: str, up: str = "Y"):
        """The model's parts ``[(material name, Mesh)]``, read once (``app/models.py``)."""
        from mtlstudio.app import models

        return models.parts(path, up)

    def panel_texture(self, k, tex):
        """Copy the encoded preview into this panel's own texture (so two panels can differ)."""
        hit = self.panels.get(k)
        if hit is None or hit[0].size != tex.size:
            t = self.ctx.texture(tex.size, 4)
            hit = self.panels[k] = (t, self.ctx.framebuffer(t))
        self.ctx.copy_framebuffer(hit[1], self.renderer.encoded_framebuffer(tex.size))
        self.ctx.screen.use()
        return hit[0]

    def material_thumbnail(self, state: AppState, index: int):
        """A small preview of material ``index`` for the list, or None while it is not drawn yet:
        made again when the material changes, at most ``thumb_budget`` a frame (a library of
        thousands fills in over frames instead of stalling one) and, while it keeps changing, every
        ``THUMB_EVERY`` seconds."""
        import time

        from mtlstudio.geometry.meshes import thumbnail_sphere
        from mtlstudio.preview.pipeline import prepare_material, prepare_scene
        from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Scene, Settings

        m = state.materials[index]
        key = (state.folder, m.head.raw, tuple(ln.raw for ln in m.lines))
        hit = self.thumbs.get(index)
        now = time.monotonic()
        if (hit is not None and (hit[0] == key or now - hit[3] < THUMB_EVERY)) or self.thumb_budget <= 0:
            return None if hit is None else hit[1]
        self.thumb_budget -= 1
        scene = prepare_scene(Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0))))[0]
        size = THUMB_SIZE
        self.renderer.render(prepare_material(m)[0], scene, thumbnail_sphere(size), Settings(size=size),
                             self.textures_for(state.folder, state.read_outside), read=False)
        src = self.renderer.display_texture()
        if hit is None:
            tex = self.ctx.texture((size, size), 4)
            hit = (key, tex, self.ctx.framebuffer(tex))
        self.ctx.copy_framebuffer(hit[2], self.renderer.encoded_framebuffer(src.size))
        self.thumbs[index] = (key, hit[1], hit[2], now)
        self.ctx.screen.use()
        return hit[1]

    def texture_thumbnail(self, key: str, tm, state: AppState) -> None:
        """A 64-pixel picture of a map's file (its raw texels), or the warning it gives."""
        from imgui_bundle import imgui

        from mtlstudio.mtl.statements import BY_KEYWORD
        from mtlstudio.preview.material import MapSlot

        slot = MapSlot(key, tm.path, BY_KEYWORD[key].colorspace == "srgb")
        image, warning = self.textures_for(state.folder, state.read_outside).load(slot)
        if warning:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_colored(imgui.ImVec4(1, 0.6, 0.3, 1), warning)
            imgui.pop_text_wrap_pos()
            return
        tex = self.renderer.texture(image, False, False, "bilinear")  # raw texels, as the file holds them
        self.ctx.screen.use()
        imgui.image(imgui.ImTextureRef(tex.glo), imgui.ImVec2(64, 64), imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))


#: the backgrounds behind the preview (ImGui colours, 0xAABBGGRR)
BACKGROUNDS = {"grey": (0xFF595959, 0xFF595959), "checker": (0xFF9A9A9A, 0xFF5C5C5C), "black": (0xFF000000, 0xFF000000)}


def draw_background(dl, pos, size: int, kind: str, squares: int = 16) -> None:
    """Fill the picture's square before it is drawn: one colour, or a checker (transparency shows)."""
    from imgui_bundle import imgui

    a, b = BACKGROUNDS.get(kind, BACKGROUNDS["grey"])
    dl.add_rect_filled(pos, imgui.ImVec2(pos.x + size, pos.y + size), a)
    if a == b:
        return
    step = size / squares
    for i in range(squares):
        for j in range(i % 2, squares, 2):
            x, y = pos.x + j * step, pos.y + i * step
            dl.add_rect_filled(imgui.ImVec2(x, y), imgui.ImVec2(x + step, y + step), b)


def light_marks(scene, size: int) -> list:
    """Where each light is seen from the camera, for the overlay: ``(kind, x, y)`` in the picture's
    pixels (y down; ``light_handles.mark``), None where it is behind the camera."""
    from mtlstudio.app.light_handles import mark

    out = []
    for lt in scene.lights:
        m = mark(lt, scene.camera, size)
        out.append((lt.type,) + (m if m is not None else (None, None)))
    return out


def draw_lights(dl, pos, size: int, scene, hot: int | None = None) -> None:
    """The lights over the picture: a line from the centre toward a directional light, a dot where
    a point or spot light is (yellow; off the picture: clamped to its edge); the handle under the
    pointer or being dragged (``hot``) ringed."""
    from imgui_bundle import imgui

    colour = 0xFF40D0FF
    centre = imgui.ImVec2(pos.x + size / 2, pos.y + size / 2)
    for i, (kind, x, y) in enumerate(light_marks(scene, size)):
        if x is None:
            continue
        x, y = min(max(x, 4.0), size - 4.0), min(max(y, 4.0), size - 4.0)
        p = imgui.ImVec2(pos.x + x, pos.y + y)
        if kind == "directional":
            dl.add_line(centre, p, colour, 2.0)
        dl.add_circle_filled(p, 5.0, colour)
        if i == hot:
            dl.add_circle(p, 9.0, 0xFFFFFFFF, 0, 2.0)
