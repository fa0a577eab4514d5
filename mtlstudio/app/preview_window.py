"""The preview larger: View > Large preview (F11: the viewport alone in the window, the other
panels hidden; F11 again gives them back) and View > Preview in its own window (the Viewport
panel undocked into a window of its own beside the editor -- an operating-system window, ImGui's
multi-viewports -- for a second monitor; again: back in its place in the layout)."""

from __future__ import annotations

VIEWPORT = "Viewport"
DETACHED_SIZE = (720, 760)  # the preview's own window, at 100 %


class PreviewWindowActions:
    """For ``main.Editor``: ``hidden_panels`` (the large preview) and ``detaching`` (the frames at
    which the undocked preview is placed beside the window)."""

    hidden_panels: list = []
    detaching = None

    def cmd_large_preview(self):
        """The viewport alone, as large as the window; again: the other panels back as they were."""
        from imgui_bundle import hello_imgui

        windows = hello_imgui.get_runner_params().docking_params.dockable_windows
        if self.hidden_panels:
            for w in windows:
                w.is_visible = w.is_visible or w.label in self.hidden_panels
            self.hidden_panels = []
            return
        self.hidden_panels = [w.label for w in windows if w.is_visible and w.label != VIEWPORT]
        for w in windows:
            w.is_visible = w.label == VIEWPORT

    def preview_detached(self) -> bool:
        """Whether the preview is in a window of its own (not docked in the editor's layout)."""
        from imgui_bundle import imgui

        win = imgui.internal.find_window_by_name(VIEWPORT)
        return win is not None and win.dock_id == 0 and win.viewport_id != imgui.get_main_viewport().id_

    def cmd_detach_preview(self):
        """Undock the preview into its own window (placed beside the editor a frame later), or
        dock it back where it was."""
        from imgui_bundle import hello_imgui, imgui

        win = imgui.internal.find_window_by_name(VIEWPORT)
        if win is None:
            return
        if win.dock_id == 0:  # (floating: back into the layout's centre)
            node = hello_imgui.get_runner_params().docking_params.dock_space_id_from_name("MainDockSpace")
            if node is not None:
                imgui.internal.dock_builder_dock_window(VIEWPORT, node)
            return
        imgui.internal.dock_context_queue_undock_window(imgui.get_current_context(), win)
        self.detaching = (self.frame + 2, self.frame + 4)  # (placed twice: the undock settles over frames)

    def place_detached(self) -> None:
        """After the frame that undocked it: the preview's window beside the editor's."""
        from imgui_bundle import imgui

        if self.detaching is None or self.frame not in self.detaching:
            return
        if self.frame == self.detaching[-1]:
            self.detaching = None
        win = imgui.internal.find_window_by_name(VIEWPORT)
        if win is None:
            return
        main = imgui.get_main_viewport()
        scale = imgui.get_style().font_scale_main
        imgui.internal.set_window_pos(win, imgui.ImVec2(main.pos.x + main.size.x + 8, main.pos.y))
        imgui.internal.set_window_size(win, imgui.ImVec2(DETACHED_SIZE[0] * scale, DETACHED_SIZE[1] * scale))


__all__ = ["PreviewWindowActions"]
