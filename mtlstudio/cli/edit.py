"""``mtlstudio edit``: open the editor window (see docs/editor.md)."""

from __future__ import annotations

import os
import sys

from mtlstudio.mtl.document import display_text


def add_parser(sub):
    e = sub.add_parser("edit", help="the material editor (a window; Dear ImGui)",
                       description="Open an MTL library in the editor: a file that does not exist yet opens empty "
                                   "(Save creates it); an OBJ opens with its library (or an untitled one of its "
                                   "materials); without FILE, an untitled library (Save asks where).")
    e.add_argument("file", nargs="?", metavar="FILE.mtl|FILE.obj")
    e.add_argument("--screenshot", metavar="OUT.png", help="run --frames frames, save the window, exit")
    e.add_argument("--frames", type=int, default=None, help="frames to run before exiting (with --screenshot: 3)")
    e.add_argument("--mesh", metavar="MESH", default=None,
                   help="sphere, cube, plane, ball (a shader ball), or a model to preview the materials on: an OBJ or "
                        "a USD asset (.usd/.usda/.usdc/.usdz), its parts with the library's materials of their names")
    e.add_argument("--up", choices=("auto", "y", "z"), default="auto",
                   help="which axis of the model points up (default auto: a USD stage's upAxis, an OBJ's own "
                        "hints, else y)")
    return e


def run(args) -> int:
    from mtlstudio.app.main import run as run_editor

    from mtlstudio import kinds

    if args.file and os.path.isfile(args.file):
        why_not = kinds.accepted("edit", args.file)[1]
        if why_not:
            print(f"mtlstudio edit: error: {display_text(args.file)}: {why_not}", file=sys.stderr)
            return 1
    if args.file and not os.path.isfile(args.file):
        folder = os.path.dirname(os.path.abspath(args.file))
        new_library = not os.path.exists(args.file) and kinds.suffix_kind(args.file) == kinds.MTL and \
            os.path.isdir(folder)
        if not new_library:  # (a new .mtl opens empty; a missing OBJ, a folder or a missing folder is an error)
            why = "a folder, not a library or an OBJ" if os.path.isdir(args.file) else "no such file"
            print(f"mtlstudio edit: error: {display_text(args.file)}: {why}", file=sys.stderr)
            return 1
    from mtlstudio.geometry.meshes import BUILTIN_MESHES

    if args.mesh is not None and args.mesh not in BUILTIN_MESHES and (
            not os.path.isfile(args.mesh) or kinds.kind_of(args.mesh) not in (kinds.OBJ, kinds.USD)):
        why = "no such file" if not os.path.isfile(args.mesh) else "not an OBJ or a USD asset"
        print(f"mtlstudio edit: error: --mesh {display_text(args.mesh)}: {why}", file=sys.stderr)
        return 1
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("mtlstudio edit: error: no display to open a window on (DISPLAY is not set); on a server "
              "run it under Xvfb: xvfb-run -a mtlstudio edit ...", file=sys.stderr)
        return 1
    try:
        run_editor(args.file, screenshot=args.screenshot, frames=args.frames, up=args.up, mesh=args.mesh)
    except (OSError, ValueError) as e:
        print(f"mtlstudio edit: error: {display_text(str(e))}", file=sys.stderr)
        return 1
    except RuntimeError as e:  # the window or its OpenGL context could not be created
        print(f"mtlstudio edit: error: cannot open the window: {str(e).strip().splitlines()[0]}", file=sys.stderr)
        return 1
    return 0
