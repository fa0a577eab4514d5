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


__all__ = ["SCALES", "chosen", "monitor_scale", "remember", "saved"]
