"""Make the editor's pictures in docs/images (run under Xvfb from the repository's root):

    xvfb-run -a -s "-screen 0 1400x900x24 -noreset" python docs/make_screenshots.py

Each picture is the real window at 1280 x 800 on the sample library, set up as its caption in
docs/editor.md says, saved by the editor's own screenshot mode."""

from __future__ import annotations

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.app import main as app  # noqa: E402
from mtlstudio.app.state import SAMPLE, AppState  # noqa: E402

OUT = os.path.join(ROOT, "docs", "images")


def select(st, name):
    st.selected = next(i for i, m in enumerate(st.materials) if m.name == name)


def main_view(ed):
    select(ed.state, "checker_wood")
    ed.state.view.mesh = "ball"
    ed.state.frame()


def usd_compare(ed):
    select(ed.state, "pbr_copper")
    ed.state.view.split, ed.state.view.compare_with = True, "usdpreviewsurface"


def phong_compare(ed):
    select(ed.state, "glossy_plastic")
    ed.state.view.split, ed.state.view.compare_with = True, "phong"


def browser(ed):
    select(ed.state, "checker_wood")


def browser_open(ed):  # (once the window is laid out: the layout's first frames close popups)
    ed.pick_texture("map_Kd")
    ed.prompt.text = os.path.join(ed.state.folder, "textures") + os.sep


SHOTS = (("editor.png", main_view, 8, None), ("editor_usd_compare.png", usd_compare, 8, None),
         ("editor_compare.png", phong_compare, 8, None), ("editor_browser.png", browser, 30, browser_open))


def shoot(name: str, setup, frames: int, later=None) -> None:
    class Shot(app.Editor):
        def post_init(self):
            super().post_init()
            setup(self)

        def after_frame(self):
            super().after_frame()
            if later is not None and self.frame == 6:
                later(self)

    original = app.Editor
    app.Editor = Shot
    try:
        app.run(SAMPLE, screenshot=os.path.join(OUT, name), frames=frames, size=(1280, 800))
    finally:
        app.Editor = original
    print("wrote", os.path.join("docs", "images", name))


if __name__ == "__main__":
    for shot in SHOTS:
        if len(sys.argv) < 2 or shot[0] in sys.argv[1:]:
            shoot(*shot)
    assert AppState  # (the sample library opens as the editor opens it)
