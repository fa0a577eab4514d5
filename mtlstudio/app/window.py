"""The editor window's own GLFW calls: the title (a ``*`` while there are unsaved edits), files
dropped on the window, and clicks that arrive with the move that brought the pointer there.  imgui-bundle runs hello_imgui on its bundled GLFW shared library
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
#: void (*)(GLFWwindow *window, double x, double y)
CURSOR_CALLBACK = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_double, ctypes.c_double)
#: void (*)(GLFWwindow *window, int button, int action, int mods)
BUTTON_CALLBACK = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int)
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


def glfw_library():
    """The GLFW library imgui-bundle loaded (None where there is none)."""
    return _glfw()


def glfw_window():
    """The editor window's GLFWwindow pointer (None before it exists or with another backend)."""
    return _window()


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


class ClickSettler:
    """Clicks that come with the move that brought the pointer there reach ImGui a frame later.

    A pointer that jumps onto a tab and clicks at once (a pen tablet; any click after the window
    has idled, when the move, the press and the release wait together for one frame) hands ImGui
    the move and the press in one frame, and a docked window's tab, tested against the window
    under the pointer of the frame before, lost about one such click in five.  GLFW's cursor and
    button callbacks (ImGui's, fetched back from GLFW) are wrapped: a button event that arrives in
    the same poll as a move, and every button event after it, waits for the next frame
    (``before_frame``, called before ImGui's NewFrame), so ImGui sees the pointer arrive first.
    A press never waits more than two frames, so a pointer that never stops still clicks."""

    def __init__(self):
        self.frame = 0
        self.moved_in = -1  # the frame whose poll brought the last move
        self.waiting: list[tuple[int, tuple]] = []  # (frame of arrival, button callback arguments)
        self.installed = False
        self._button = self._cursor = None

    def install(self) -> bool:
        lib, win = _glfw(), _window()
        if lib is None or win is None:
            return False
        lib.glfwSetCursorPosCallback.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        lib.glfwSetCursorPosCallback.restype = ctypes.c_void_p
        lib.glfwSetMouseButtonCallback.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        lib.glfwSetMouseButtonCallback.restype = ctypes.c_void_p
        cursor, button = lib.glfwSetCursorPosCallback(win, None), lib.glfwSetMouseButtonCallback(win, None)
        if not cursor or not button:  # (ImGui installed none: leave them so)
            lib.glfwSetCursorPosCallback(win, cursor)
            lib.glfwSetMouseButtonCallback(win, button)
            return False
        self._cursor, self._button = CURSOR_CALLBACK(cursor), BUTTON_CALLBACK(button)
        mine = CURSOR_CALLBACK(self.moved), BUTTON_CALLBACK(self.pressed)
        _KEEP.extend(mine)
        lib.glfwSetCursorPosCallback(win, ctypes.cast(mine[0], ctypes.c_void_p))
        lib.glfwSetMouseButtonCallback(win, ctypes.cast(mine[1], ctypes.c_void_p))
        self.installed = True
        return True

    def moved(self, window, x, y):
        self.moved_in = self.frame
        self._cursor(window, x, y)

    def pressed(self, window, button, action, mods):
        if self.waiting or self.moved_in == self.frame:
            self.waiting.append((self.frame, (window, button, action, mods)))
        else:
            self._button(window, button, action, mods)

    def before_frame(self) -> None:
        """Hand ImGui the button events that waited since an earlier poll (not while the pointer
        is still arriving, up to two frames)."""
        if self.waiting and (self.moved_in < self.frame or self.waiting[0][0] <= self.frame - 2):
            ready = [args for f, args in self.waiting if f < self.frame]
            self.waiting = self.waiting[len(ready):]
            for args in ready:
                self._button(*args)
        self.frame += 1
