"""The Diagnostics tab in the real window (run under Xvfb by test_editor_gui.py).

Usage: python gui_diagnostics.py LIB.mtl RESULT.json.  It opens LIB.mtl (a missing texture and a
line with a NUL byte), shows the Diagnostics tab, clicks the missing texture's diagnostic and
records what the tab listed, what the click selected, the list's markers and the banner."""

import sys

from imgui_bundle import hello_imgui

from gui_run import run_steps


def steps(ctx, ed, result):
    st = ed.state
    hello_imgui.get_runner_params().docking_params.focus_dockable_window("Diagnostics")
    ctx.yield_(3)
    found = st.diagnostics()
    result["codes"] = [d.code for d in found]
    result["flags"] = {st.materials[i].name: f for i, f in st.flags().items()}
    result["banner"] = st.banner()
    k, d = next((k, d) for k, d in enumerate(found) if d.code == "texture-missing")
    label = f"{d.line}:{d.col}: {d.severity}: {d.message} [{d.code}]".replace("/", "\\/")
    ctx.set_ref("Diagnostics")
    ctx.item_click(f"**/{label}##{k}")
    ctx.yield_(2)
    result["selected"] = st.material.name


run_steps(sys.argv[1], sys.argv[2], steps)
