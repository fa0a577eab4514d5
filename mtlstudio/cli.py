"""The ``mtlstudio`` command line.

Exit codes: 0 success, 1 the input has errors or an edit was refused, 2 a
usage error.  No input, however broken, produces a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from . import __version__
from . import diagnostics as dg
from .check import check_file
from .document import EditError, display_text, no_gc
from .dump import document_to_json
from .fileio import write_atomic


class UsageError(Exception):
    pass


def _out(stream=None):
    return stream or sys.stdout


def _read_error(path: str, e: OSError) -> str:
    return f"{display_text(path)}:1:1: error: cannot read the file: {e.strerror or e} [io-error]"


# -- check -------------------------------------------------------------------
def cmd_check(args) -> int:
    status = 0
    for path in args.files:
        if path.lower().endswith((".usd", ".usda", ".usdc", ".usdz")):
            status |= _check_usd(path)
            continue
        try:
            _, diags = check_file(path, allow_outside=args.allow_outside)
        except OSError as e:
            print(_read_error(path, e))
            status = 1
            continue
        for d in diags:
            print(d.format(display_text(path), strict=args.strict))
            if d.is_error or args.strict:
                status = 1
    return status


def _check_usd(path: str) -> int:
    """usd-core's validators on a USD file, printed like MTL diagnostics."""
    if not os.path.isfile(path):
        print(f"{display_text(path)}:1:1: error: cannot read the file [io-error]")
        return 1
    from .usd_export import validate

    try:
        problems = validate(path)
    except Exception as e:  # a file USD cannot open
        problems = [f"USD cannot open it: {str(e).strip().splitlines()[-1] if str(e).strip() else e}"]
    for p in problems:
        print(f"{display_text(path)}:1:1: error: {p} [usd-validation]")
    return 1 if problems else 0


# -- dump --------------------------------------------------------------------
def cmd_dump(args) -> int:
    try:
        doc, diags = check_file(args.file, allow_outside=args.allow_outside)
    except OSError as e:
        print(_read_error(args.file, e), file=sys.stderr)
        return 1
    json.dump(document_to_json(doc, diags), sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")
    return 1 if dg.has_errors(diags) else 0


# -- set ---------------------------------------------------------------------
SET_USAGE = "usage: mtlstudio set FILE MATERIAL KEY VALUE... [-o OUT]"


def _parse_set_args(argv: list[str]):
    out = None
    rest = list(argv)
    if "-h" in rest[:1] or "--help" in rest[:1]:
        print(SET_USAGE + "\n\nSet statement KEY of MATERIAL to VALUE (edits FILE in place, atomically, "
              "or writes OUT).\nKEY is any MTL statement (Kd, Ns, map_Kd, bump...); 'newmtl' renames the material.")
        raise SystemExit(0)
    # -o OUT before the positionals, or as the last two words
    while rest and rest[0] in ("-o", "--output") or rest and rest[0].startswith("--output="):
        if rest[0].startswith("--output="):
            out, rest = rest[0].split("=", 1)[1], rest[1:]
        elif len(rest) >= 2:
            out, rest = rest[1], rest[2:]
        else:
            raise UsageError("-o needs a file name")
    if len(rest) >= 2 and rest[-2] in ("-o", "--output"):
        out, rest = rest[-1], rest[:-2]
    elif rest and rest[-1].startswith("--output="):
        out, rest = rest[-1].split("=", 1)[1], rest[:-1]
    if len(rest) < 3:
        raise UsageError("set needs FILE MATERIAL KEY VALUE...")
    return rest[0], rest[1], rest[2], rest[3:], out


def cmd_set(argv: list[str]) -> int:
    path, name, key, values, out = _parse_set_args(argv)
    where = display_text(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        print(_read_error(path, e), file=sys.stderr)
        return 1
    from .document import parse

    doc = parse(data)
    if doc.binary_at is not None:
        print(f"{where}: error: the file holds NUL bytes: not a text MTL file [binary-file]", file=sys.stderr)
        return 1
    try:
        mat = doc.material(name)
    except KeyError:
        names = ", ".join(m.display_name for m in doc.materials) or "none"
        print(f"{where}: error: no material named '{display_text(name)}' (materials: {names})", file=sys.stderr)
        return 1
    try:
        if key.lower() == "newmtl":
            if len(values) < 1:
                raise EditError("newmtl expects a name")
            mat.rename(" ".join(values))
        else:
            mat.set_text(key, " ".join(values))
    except EditError as e:
        print(f"{where}: error: material '{mat.display_name}': {display_text(str(e))}", file=sys.stderr)
        return 1
    target = out or path
    try:
        write_atomic(target, doc.write())
    except OSError as e:
        print(f"{display_text(target)}: error: cannot write: {e.strerror or e}", file=sys.stderr)
        return 1
    return 0


# -- main --------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mtlstudio", description="Material authoring for Wavefront MTL files.")
    p.add_argument("--version", action="version", version=f"mtlstudio {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    c = sub.add_parser("check", help="report errors and warnings of MTL files",
                       description="Print diagnostics as path:line:col: severity: message [code].")
    c.add_argument("files", nargs="+", metavar="FILE")
    c.add_argument("--strict", action="store_true", help="treat warnings as errors")
    c.add_argument("--allow-outside", action="store_true",
                   help="look up texture paths that leave the MTL's folder")

    d = sub.add_parser("dump", help="print the materials of an MTL file as JSON")
    d.add_argument("file", metavar="FILE")
    d.add_argument("--allow-outside", action="store_true",
                   help="look up texture paths that leave the MTL's folder")

    from .render_cli import add_parser as add_render

    add_render(sub)
    from .thumbs_cli import add_parser as add_thumbs

    add_thumbs(sub)
    from .bench_cli import add_parser as add_bench
    from .convert_cli import add_parser as add_convert

    e = sub.add_parser("edit", help="the material editor (a window; Dear ImGui)",
                       description="Open an MTL library (default: the bundled sample library) in the editor.")
    e.add_argument("file", nargs="?", metavar="FILE.mtl|FILE.obj")
    e.add_argument("--screenshot", metavar="OUT.png", help="run --frames frames, save the window, exit")
    e.add_argument("--frames", type=int, default=None, help="frames to run before exiting (with --screenshot: 3)")

    add_convert(sub)

    add_bench(sub)

    sub.add_parser("set", help="set one statement of one material (atomic, minimal diff)", add_help=False,
                   usage=SET_USAGE[len("usage: "):])
    return p


def _setup_streams():
    for s in (sys.stdout, sys.stderr):
        try:
            enc = (s.encoding or "").lower().replace("-", "")
            s.reconfigure(errors="surrogateescape" if enc == "utf8" else "backslashreplace")
        except (AttributeError, ValueError):
            pass


def main(argv: list[str] | None = None) -> int:
    _setup_streams()
    argv = list(sys.argv[1:] if argv is None else argv)
    # a command over possibly huge files: the cyclic GC would only re-scan the
    # document's objects (documents make no reference cycles)
    with no_gc():
        return _main(argv)


def _main(argv: list[str]) -> int:
    try:
        if argv and argv[0] == "set":
            return cmd_set(argv[1:])
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        if args.command == "render":
            from .render_cli import cmd_render

            return cmd_render(args)
        if args.command == "thumbs":
            from .thumbs_cli import cmd_thumbs

            return cmd_thumbs(args)
        if args.command == "edit":
            from .editor.app import run

            if args.file and not os.path.isfile(args.file):
                print(f"mtlstudio edit: error: {display_text(args.file)}: no such file", file=sys.stderr)
                return 1
            if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                print("mtlstudio edit: error: no display to open a window on (DISPLAY is not set); on a server "
                      "run it under Xvfb: xvfb-run -a mtlstudio edit ...", file=sys.stderr)
                return 1
            try:
                run(args.file, screenshot=args.screenshot, frames=args.frames)
            except (OSError, ValueError) as e:
                print(f"mtlstudio edit: error: {display_text(str(e))}", file=sys.stderr)
                return 1
            except RuntimeError as e:  # the window or its OpenGL context could not be created
                print(f"mtlstudio edit: error: cannot open the window: {str(e).strip().splitlines()[0]}",
                      file=sys.stderr)
                return 1
            return 0
        if args.command == "convert":
            from .convert_cli import cmd_convert

            return cmd_convert(args)
        if args.command == "bench":
            from .bench_cli import cmd_bench

            return cmd_bench(args)
        return {"check": cmd_check, "dump": cmd_dump}[args.command](args)
    except UsageError as e:
        print(f"mtlstudio: error: {e}\n{SET_USAGE}", file=sys.stderr)
        return 2
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0
    except Exception as e:  # a bug: say so plainly, no traceback
        print(f"mtlstudio: internal error: {type(e).__name__}: {e} (please report it)", file=sys.stderr)
        if os.environ.get("MTLSTUDIO_DEBUG"):
            raise
        return 3


if __name__ == "__main__":
    sys.exit(main())
