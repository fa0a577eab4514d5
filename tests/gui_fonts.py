"""Names in other scripts (run under Xvfb by test_editor_gui.py).

Usage: python gui_fonts.py LIB.mtl RESULT.json.  It opens the editor on LIB.mtl (names in
Hebrew, Armenian and one private-use character no font has), lets the list and the inspector
show them for a few frames, and records what the list showed and which fonts were merged."""

import json
import sys

from imgui_bundle import hello_imgui, imgui

from mtlstudio.app import main as app

lib, result_path = sys.argv[1], sys.argv[2]
result = {}


def register(ed):
    te = imgui.test_engine
    engine = hello_imgui.get_imgui_test_engine()
    test = te.register_test(engine, "fonts", "names-in-any-script")

    def run(ctx):
        ctx.yield_(6)  # (a frame notes the missing characters, the next merges a font, then shown)
        font = imgui.get_font()
        result["shown"] = {m.name: ed.shown_name(m.display_name) for m in ed.state.materials}
        result["covered"] = {m.name: all(c.isascii() or font.is_glyph_in_font(ord(c)) for c in m.name)
                             for m in ed.state.materials}
        result["merged"] = ed.fonts.merged
        result["completed"] = True
        hello_imgui.get_runner_params().app_shall_exit = True

    test.test_func = run
    te.queue_test(engine, test)


app.run(lib, register_tests=register, frames=600)
with open(result_path, "w") as f:
    json.dump(result, f)
