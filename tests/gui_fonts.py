"""Names in other scripts (run under Xvfb by test_editor_gui.py).

Usage: python gui_fonts.py LIB.mtl RESULT.json.  It opens the editor on LIB.mtl (names in
Hebrew, Armenian and one private-use character no font has), lets the list and the inspector
show them for a few frames, and records what the list showed and which fonts were merged."""

import sys

from imgui_bundle import imgui

from gui_run import run_steps


def steps(ctx, ed, result):
    ctx.yield_(6)  # (a frame notes the missing characters, the next merges a font, then shown)
    font = imgui.get_font()
    result["shown"] = {m.name: ed.shown_name(m.display_name) for m in ed.state.materials}
    result["covered"] = {m.name: all(c.isascii() or font.is_glyph_in_font(ord(c)) for c in m.name)
                         for m in ed.state.materials}
    result["merged"] = ed.fonts.merged


run_steps(sys.argv[1], sys.argv[2], steps)
