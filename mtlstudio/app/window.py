"""The editor window's own GLFW calls: the title (a ``*`` while there are unsaved edits) and files
dropped on the window.  imgui-bundle runs hello_imgui on its bundled GLFW shared library
(``imgui_bundle/libglfw.so.3``); that same library, already loaded in this process, is called
through ctypes, so no second GLFW (the ``glfw`` package would bring its own) touches the window.
Where the library or the window is not there (another backend, a platform without it), the
functions do nothing."""

from __future__ import annotations

import ctypes
import os
import sys

_LIBRARY = {"linux": "libglfw.so.3", "darwin": "libglfw.3.dylib", "win32": "glfw3.dll"}
#: void (*)(GLFWwindow *window, int path_count, const char *paths[])
DROP_CALLBACK = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_char_p))
_KEEP: list = []  # the ctypes callback objects, alive as long as the window


def _glfw():
    import imgui_bundle

    name = _LIBRARY.get(sys.platform, _LIBRARY["linux"] if sys.platform.startswith("linux") else "")
    path = os.path.join(os.path.dirname(imgui_bundle.__file__), name)
    try:
        return ctypes.CDLL(path) if name and os.path.exists(path) else None
    except OSError:
        return None


def _window():
    from imgui_bundle import hello_imgui

    try:
        address = hello_imgui.get_glfw_window_address()
    except Exception:  # not the GLFW backend
        return None
    return ctypes.c_void_p(address) if address else None


def set_title(text: str) -> bool:
    lib, win = _glfw(), _window()
    if lib is None or win is None:
        return False
    lib.glfwSetWindowTitle.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.glfwSetWindowTitle(win, text.encode("utf-8", "replace"))
    return True


def on_drop(handler) -> bool:
    """Call ``handler(paths)`` with the files dropped on the window (after the window exists)."""
    lib, win = _glfw(), _window()
    if lib is None or win is None:
        return False

    def dropped(_window, count, paths):
        handler([os.fsdecode(paths[i]) for i in range(count)])

    cb = DROP_CALLBACK(dropped)
    _KEEP.append(cb)
    lib.glfwSetDropCallback.argtypes = [ctypes.c_void_p, DROP_CALLBACK]
    lib.glfwSetDropCallback.restype = ctypes.c_void_p
    lib.glfwSetDropCallback(win, cb)
    return True
