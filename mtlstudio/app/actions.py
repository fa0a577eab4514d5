"""The editor's file actions (``Editor`` takes them from ``FileActions``): open, new, drop,
export USD and thumbnails.  They act on ``self.state`` and tell the user through its message."""

from __future__ import annotations

import os

from mtlstudio.app.state import AppState


class FileActions:
    def dropped(self, paths: list[str]) -> None:
        """Files dropped on the window: a library or an OBJ opens (asking first if there are unsaved
        edits); an image dropped on a texture slot is assigned to it (``assign_texture``)."""
        from mtlstudio import kinds

        for path in paths:
            kind = kinds.kind_of(path)
            if kind == kinds.USD:  # a USD asset: its meshes become the preview mesh
                self.show_model(path)
                return
            if kind in kinds.ACCEPTS["edit"]:
                self.discard_then(lambda p=path: self.open_file(p))
                return
            if self.hovered_slot and kind == kinds.IMAGE:
                self.assign_texture(self.hovered_slot, path)
                return
        self.state.message = "drop a .mtl or .obj on the window to open it, a USD asset to preview on it, or an " \
                             "image on a texture slot"

    def assign_texture(self, key: str, path: str) -> bool:
        """Set the selected material's map ``key`` to the image ``path``, named relative to the
        library; a file outside the library's folder (unless this library reads outside) asks
        first: copy it beside the library, or read outside (``outside.py``)."""
        from mtlstudio.app import outside
        from mtlstudio.app.prompts import OUTSIDE, Prompt

        st = self.state
        if st.material is None:
            return False
        if outside.leaves(st.folder, path) and not st.read_outside:
            self.prompt = Prompt(OUTSIDE, title=key, text=os.path.abspath(path))
            return True
        name = outside.name_for(st.folder, path)
        tm = st.material.get(key)
        done = st.set_value(key, type(tm)(name, tm.options)) if tm is not None else st.set_text(key, name)
        if done:
            st.message = f"{key} {name}"
        return done

    def outside_copy(self) -> None:
        """The outside question's "copy": the file copied into ``textures/`` and assigned."""
        from mtlstudio.app import outside

        key, path, self.prompt = self.prompt.title, self.prompt.text, None
        try:
            name = outside.copy_beside(self.state.folder, path)
        except OSError as e:
            self.state.message = f"not copied: {e.strerror or e}"
            return
        self.assign_texture(key, os.path.join(self.state.folder, name))
        self.state.message = f"{key} {name} (copied from {path})"

    def outside_read(self) -> None:
        """The outside question's "read outside": this library reads outside its folder from now
        on (remembered), and the file is assigned as it lies."""
        from mtlstudio.app import outside

        key, path, self.prompt = self.prompt.title, self.prompt.text, None
        outside.switch(self.state, True)
        self.assign_texture(key, path)

    def copy_outside_maps(self) -> None:
        """The banner's "copy them": every map outside the folder copied beside the library."""
        from mtlstudio.app import outside

        done, failed = outside.copy_all(self.state)
        self.state.message = f"{done} map(s) copied into {outside.TEXTURES}/" + \
            (f"; not copied: {'; '.join(failed)}" if failed else "")

    def show_model(self, path: str) -> bool:
        """Preview on a model's meshes (an OBJ or a USD asset), the library staying open."""
        try:
            self.state.show_model(path)
        except (OSError, ValueError) as e:
            self.state.message = f"cannot preview on {os.path.basename(path)}: {e}"
            return False
        self.state.message = f"previewing on {os.path.basename(path)}"
        return True

    def open_file(self, path: str) -> bool:
        """Open a library or an OBJ in place of the current one (False, with a message, if it cannot)."""
        from mtlstudio.app import recent

        try:
            new = AppState.open(path)
        except (OSError, ValueError) as e:
            self.state.message = f"cannot open {os.path.basename(path)}: {e}"
            return False
        self._switch_to(new)
        recent.add(path)
        return True

    def new_library(self) -> None:
        self._switch_to(AppState.open(None))

    def _switch_to(self, new: AppState) -> None:
        """Show ``new`` in place of the current document, under the same lights and settings."""
        old = self.state.view
        new.view.lights, new.view.ambient, new.view.settings = old.lights, old.ambient, old.settings
        self.state = new
        if self.viewport is not None:
            self.viewport.invalidate()

    def export_usd_to(self, path: str) -> bool:
        if not path.lower().endswith((".usda", ".usdc")):
            self.state.message = "a USD export ends in .usda or .usdc (convert makes usdz packages)"
            return False
        self.export_usd(path)
        return True

    def thumbnails_to(self, folder: str) -> bool:
        self.thumbnails(folder)
        return True

    def export_usd(self, out: str | None = None):
        from mtlstudio.mtl.resolver import FileResolver
        from mtlstudio.usd.export import convert_document

        st = self.state
        out = out or os.path.splitext(st.suggested_path())[0] + ".usda"
        convert_document(st.library.doc, out, out, resolver=FileResolver(st.folder, allow_outside=st.read_outside))
        st.message = f"exported {os.path.basename(out)}"

    def thumbnails(self, out: str | None = None):
        """Thumbnails of the library as edited (the file is not saved: only Save writes it), in
        ``out`` (default ``thumbs/<library>/`` next to it)."""
        from mtlstudio.app.thumbnails import write_thumbnails

        st = self.state
        out = out or os.path.join(st.folder, "thumbs", os.path.splitext(st.title)[0])
        from mtlstudio.preview.pipeline import shared_gpu_renderer

        # the window's renderer (its GL context), or without a window a headless one
        n = write_thumbnails(st.library.doc, st.folder, out, self.renderer or shared_gpu_renderer(),
                             allow_outside=st.read_outside)
        if self.viewport is not None:
            self.viewport.invalidate()  # (the renderer drew elsewhere: the viewport draws again)
        st.message = f"{n} thumbnail(s) in {out} (the library itself is not saved)"
