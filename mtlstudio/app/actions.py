"""The editor's file actions (``Editor`` takes them from ``FileActions``): open, new, drop,
export USD and thumbnails.  They act on ``self.state`` and tell the user through its message."""

from __future__ import annotations

import os

from mtlstudio.app.state import AppState


class FileActions:
    def dropped(self, paths: list[str]) -> None:
        """Files dropped on the window: a library or an OBJ opens (asking first if there are unsaved
        edits); an image dropped on a texture slot is assigned to it (relative to the library)."""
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
                rel = os.path.relpath(path, self.state.folder).replace(os.sep, "/")
                tm = self.state.material.get(self.hovered_slot) if self.state.material is not None else None
                if tm is not None:
                    self.state.set_value(self.hovered_slot, type(tm)(rel, tm.options))
                else:
                    self.state.set_text(self.hovered_slot, rel)
                self.state.message = f"{self.hovered_slot} {rel}"
                return
        self.state.message = "drop a .mtl or .obj on the window to open it, a USD asset to preview on it, or an " \
                             "image on a texture slot"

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
        convert_document(st.library.doc, out, out, resolver=FileResolver(st.folder))
        st.message = f"exported {os.path.basename(out)}"

    def thumbnails(self, out: str | None = None):
        """Thumbnails of the library as edited (the file is not saved: only Save writes it), in
        ``out`` (default ``thumbs/<library>/`` next to it)."""
        from mtlstudio.app.thumbnails import write_thumbnails

        st = self.state
        out = out or os.path.join(st.folder, "thumbs", os.path.splitext(st.title)[0])
        from mtlstudio.preview.pipeline import shared_gpu_renderer

        # the window's renderer (its GL context), or without a window a headless one
        n = write_thumbnails(st.library.doc, st.folder, out, self.renderer or shared_gpu_renderer())
        if self.viewport is not None:
            self.viewport.invalidate()  # (the renderer drew elsewhere: the viewport draws again)
        st.message = f"{n} thumbnail(s) in {out} (the library itself is not saved)"
