"""The editor's UI scale (View > UI scale): 75 % to 200 %, or the monitor's content scale (the
default: what the window system says the screen wants, 100 % on a plain display).  The choice is
remembered in ``$XDG_CONFIG_HOME/mtlstudio/ui_scale.json``."""

from __future__ import annotations

import ctypes

from mtlstudio.app import recent

SCALES = (0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
SCALE_FILE = "ui_scale.json"


def monitor_scale() -> float:
    """The window's content scale as GLFW reports it (1.0 where it cannot be asked)."""
    from mtlstudio.app import window

    lib, win = window.glfw_library(), window.glfw_window()
    if lib is None or win is None:
        return 1.0
    x, y = ctypes.c_float(), ctypes.c_float()
    lib.glfwGetWindowContentScale.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_float),
                                              ctypes.POINTER(ctypes.c_float)]
    lib.glfwGetWindowContentScale(win, ctypes.byref(x), ctypes.byref(y))
    s = max(x.value, y.value)
    return s if 0.5 <= s <= 4.0 else 1.0


def saved() -> float | None:
    """The remembered choice (None: the monitor's)."""
    items = recent.read_list(SCALE_FILE)
    try:
        s = float(items[0]) if items else None
    except ValueError:
        return None
    return s if s in SCALES else None


def remember(scale: float | None) -> None:
    recent.write_list(SCALE_FILE, [] if scale is None else [repr(float(scale))])


def chosen(scale: float | None) -> float:
    """The scale to apply: the one chosen (kept within 75-200 %), else the monitor's."""
    if scale is None:
        return monitor_scale()
    return min(max(float(scale), SCALES[0]), SCALES[-1])


class ScaleActions:
    """View > UI scale, for ``main.Editor`` (its ``setup_style``, ``want_scale``, ``ui_scale``)."""

    def set_ui_scale(self, scale: float | None) -> None:
        """View > UI scale: 0.75 to 2.0 (None: the monitor's), applied before the next frame and
        remembered."""
        self.want_scale = chosen(scale)
        remember(scale)

    def apply_ui_scale(self, scale: float) -> None:
        """The style's sizes and the fonts at ``scale`` (from the default style, so scales never
        compound)."""
        from imgui_bundle import imgui

        self.setup_style()
        style = imgui.get_style()
        style.scale_all_sizes(scale)
        style.font_scale_main = scale / monitor_scale()  # (hello_imgui loads fonts at the monitor's)
        self.ui_scale = scale

    def menu_ui_scale(self):
        from imgui_bundle import imgui

        now = saved()
        auto = f"the monitor's ({round(100 * monitor_scale())} %)"
        if imgui.menu_item(auto, "", now is None)[0]:
            self.set_ui_scale(None)
        for s in SCALES:
            if imgui.menu_item(f"{round(100 * s)} %", "", now == s)[0]:
                self.set_ui_scale(s)


__all__ = ["SCALES", "ScaleActions", "chosen", "monitor_scale", "remember", "saved"]
