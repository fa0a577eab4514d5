"""The ``mtlstudio`` command line: one module per command, each with ``add_parser(sub)`` and
``run(args)``; this module only builds the parser and dispatches.

Exit codes: 0 success, 1 the input has errors or an edit was refused, 2 a usage error, 130 when
interrupted.  No input, however broken, produces a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from mtlstudio.cli.common import UsageError
from mtlstudio.mtl.document import no_gc
from mtlstudio.version import VERSION

#: the commands in the order ``--help`` lists them; each is the module ``mtlstudio.cli.<name>``
COMMANDS = ("check", "dump", "render", "thumbs", "edit", "convert", "bench", "set")


def _command(name: str):
    return importlib.import_module(f"mtlstudio.cli.{name}")


def _columns() -> int:
    """The terminal's width as ``shutil.get_terminal_size`` finds it ($COLUMNS, else the terminal
    of standard output, else 80), without importing shutil (with bz2 and lzma: argparse's help
    formatter imports it for every parser: a share of every command's start-up, docs/benchmarks.md)."""
    try:
        columns = int(os.environ.get("COLUMNS", "0"))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns if columns > 0 else 80


class _Formatter(argparse.HelpFormatter):
    def __init__(self, prog, indent_increment=2, max_help_position=24, width=None):
        super().__init__(prog, indent_increment, max_help_position, _columns() - 2 if width is None else width)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose help is laid out by ``_Formatter`` (its subcommands' parsers too)."""

    def __init__(self, *args, formatter_class=_Formatter, **kwargs):
        super().__init__(*args, formatter_class=formatter_class, **kwargs)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole parser, or with ``only`` a command's own (the same usage and help for it, without
    importing every other command's module: a start-up cost of a short ``convert``)."""
    p = _Parser(prog="mtlstudio", description="Material authoring for Wavefront MTL files.")
    p.add_argument("--version", action="version", version=f"mtlstudio {VERSION}")
    p.add_argument("--max-file-mb", metavar="MB", help="the largest input file read, before the command (default "
                                                        "512; also MTLSTUDIO_MAX_FILE_MB)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS if only is None else (only,):
        _command(name).add_parser(sub)
    return p


def _setup_streams():
    for s in (sys.stdout, sys.stderr):
        try:
            enc = (s.encoding or "").lower().replace("-", "")
            s.reconfigure(errors="surrogateescape" if enc == "utf8" else "backslashreplace")
        except (AttributeError, ValueError):
            pass


def _quiet_stdout() -> None:
    """After standard output failed (a closed pipe, a full disk), point it at /dev/null so that the
    interpreter's last flush does not print a second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _plain_warning(message, category, filename, lineno, file=None, line=None):
    """A Python warning from a library (numpy overflow...) as one line, without a source path."""
    print(f"mtlstudio: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run one command line (``sys.argv[1:]`` by default); returns the exit status."""
    _setup_streams()
    warnings.showwarning = _plain_warning
    argv = list(sys.argv[1:] if argv is None else argv)
    # a command over possibly huge files: the cyclic GC would only re-scan the
    # document's objects (documents make no reference cycles)
    with no_gc():
        return _main(argv)


def _limits(argv: list[str]) -> list[str]:
    """``--max-file-mb N`` before the command: the largest input file read (default 512 MB), for
    this process and the workers it starts (through ``MTLSTUDIO_MAX_FILE_MB``)."""
    from mtlstudio.mtl import resolver

    while argv and argv[0].startswith("--max-file-mb"):
        word = argv.pop(0)
        value = word.split("=", 1)[1] if "=" in word else (argv.pop(0) if argv else "")
        try:
            mb = float(value)
            if not 0 < mb <= 2 ** 30:  # (nan, inf and 1e99 too)
                raise ValueError
        except ValueError:
            raise UsageError(f"--max-file-mb needs a size in MB above 0 and at most {2 ** 30}, got {value!r}") from None
        os.environ["MTLSTUDIO_MAX_FILE_MB"] = value
        resolver.MAX_FILE_BYTES, resolver.LIMIT_PROBLEM = int(mb * 2 ** 20), None
    # a limit set in the environment that is not a number: said once, before any work
    problem = resolver.LIMIT_PROBLEM or resolver.limit_from_env("MTLSTUDIO_MAX_TEXTURE_PIXELS", 1, 1, 2.0 ** 40)[1]
    if problem:
        raise UsageError(problem)
    return argv


def _main(argv: list[str]) -> int:
    from mtlstudio.cli.set import SET_USAGE

    command = next((w for w in argv if not w.startswith("-")), None)
    try:
        argv = _limits(argv)
        if argv and argv[0] == "set":  # read by hand: its values may start with a dash
            return _command("set").run(argv[1:])
        parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        return _command(args.command).run(args)
    except UsageError as e:  # (the usage of set after its own errors only)
        print(f"mtlstudio: error: {e}" + (f"\n{SET_USAGE}" if command == "set" else ""), file=sys.stderr)
        return 2
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    except KeyboardInterrupt:
        return 130
    except MemoryError:  # (out of memory: say it plainly, not as "MemoryError:" with an empty message)
        print(f"mtlstudio: error: out of memory ({command or 'mtlstudio'} needed more than this machine or "
              "its limits allow: try a smaller input, or --jobs 1)", file=sys.stderr)
        return 1
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except OSError as e:  # the machine's side (a full disk, an unwritable folder): one line, no traceback
        where = f"{e.filename}: " if e.filename and str(e.filename) not in str(e.strerror) else ""
        print(f"mtlstudio: error: {where}{e.strerror or e}", file=sys.stderr)
        _quiet_stdout()
        return 1
    except Exception as e:  # a bug: say so plainly, no traceback
        print(f"mtlstudio: internal error: {type(e).__name__}: {e} (please report it)", file=sys.stderr)
        if os.environ.get("MTLSTUDIO_DEBUG"):
            raise
        return 3
