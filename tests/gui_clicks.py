"""Clicks after the editor has idled (run under Xvfb by test_editor_gui.py).

Usage: python gui_clicks.py LIB.mtl RESULT.json TRIALS.  It opens the editor on LIB.mtl with idling
on (after 0.3 s without input), and from a second thread sends real X events through XTest, as a
pen tablet does: the pointer waits on the viewport until the window idles, then jumps onto a
docked window's tab and clicks at once (the move, the press and the release in one flush).
RESULT.json says, for each click, whether the window idled before it and whether the tab it
clicked was selected after it.
"""

import ctypes
import json
import sys
import threading
import time

from imgui_bundle import hello_imgui, imgui

from mtlstudio.app import main as app

lib, result_path, trials = sys.argv[1], sys.argv[2], int(sys.argv[3])
TABS = ("Lights", "Materials", "Diagnostics", "MTL text")  # two pairs: each click changes a tab
seen = {"tabs": {}, "selected": set(), "frames": [], "viewport": None}
result = {"clicks": []}


def xtest():
    x11, tst = ctypes.CDLL("libX11.so.6"), ctypes.CDLL("libXtst.so.6")
    x11.XOpenDisplay.restype, x11.XOpenDisplay.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    x11.XFlush.argtypes = [ctypes.c_void_p]
    tst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_ulong]
    tst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
    return x11, tst, x11.XOpenDisplay(None)


def watch():
    """Each frame, on the GUI thread: where each tab is and which are selected, and whether the
    runner idled (waited for events) before this frame."""
    for name in TABS:
        win = imgui.internal.find_window_by_name(name)
        node = win.dock_node if win is not None else None
        if node is None or node.tab_bar is None:
            continue
        tab = imgui.internal.tab_bar_find_tab_by_id(node.tab_bar, win.tab_id)
        if tab is None:
            continue
        bar = node.tab_bar.bar_rect
        seen["tabs"][name] = (bar.min.x + tab.offset + tab.width / 2, (bar.min.y + bar.max.y) / 2)
        (seen["selected"].add if node.selected_tab_id == win.tab_id else seen["selected"].discard)(name)
    vp = imgui.internal.find_window_by_name("Viewport")
    if vp is not None:
        seen["viewport"] = (vp.pos.x + vp.size.x / 2, vp.pos.y + vp.size.y / 2)
    seen["frames"].append((time.perf_counter(), hello_imgui.get_runner_params().fps_idling.is_idling))


def drive():
    x11, tst, dpy = xtest()

    def move(x, y):
        tst.XTestFakeMotionEvent(dpy, -1, int(x), int(y), 0)

    try:
        time.sleep(2.0)  # (the window shown and laid out)
        for i in range(trials):
            name = TABS[i % len(TABS)]
            move(*seen["viewport"])
            x11.XFlush(dpy)
            time.sleep(0.9)  # (idling from 0.3 s after that move, on a slow machine too)
            clicked = time.perf_counter()
            move(*seen["tabs"][name])
            tst.XTestFakeButtonEvent(dpy, 1, 1, 0)
            tst.XTestFakeButtonEvent(dpy, 1, 0, 0)
            x11.XFlush(dpy)  # (one flush: the window reads the three together)
            time.sleep(0.8)  # (the press a frame after the move, the release a frame later)
            # the frame that read the click had waited for events (the runner was idling)
            idled = next((idle for t, idle in list(seen["frames"]) if t > clicked), False)
            result["clicks"].append({"tab": name, "idled": idled, "selected": name in seen["selected"]})
        result["completed"] = True
    finally:
        hello_imgui.get_runner_params().app_shall_exit = True


class Watched(app.Editor):
    def post_init(self):
        super().post_init()
        result["settler"] = self.clicks.installed
        threading.Thread(target=drive, daemon=True).start()

    def draw_viewport(self):
        watch()
        super().draw_viewport()


app.Editor = Watched  # (run() makes the editor of this class)
app.run(lib, seconds=30 + 3 * trials, idle_after=0.3)
with open(result_path, "w") as f:
    json.dump(result, f)
