"""``mtlstudio set FILE MATERIAL KEY VALUE... [-o OUT]``: one statement, the smallest diff, atomically.

Its arguments are read by hand (not argparse): values may start with a dash (``-s 2 2``).
"""

from __future__ import annotations

import contextlib
import os
import stat
import sys

from mtlstudio.cli.common import UsageError, read_error
from mtlstudio.fileio import write_atomic
from mtlstudio.mtl.document import EditError, display_text

SET_USAGE = "usage: mtlstudio set [--force] FILE MATERIAL KEY VALUE... [-o OUT]"


def _parse_set_args(argv: list[str]):
    out = None
    rest = list(argv)
    force = False
    while rest and rest[0] == "--force" or rest and rest[-1] == "--force":
        rest.remove("--force")
        force = True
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
    if out is not None and not out:
        raise UsageError("-o needs a file name (got an empty one)")
    return rest[0], rest[1], rest[2], rest[3:], out, force


@contextlib.contextmanager
def _locked(path: str):
    """The file opened and locked (``fcntl.flock``) against other ``set`` runs; if another run
    replaced it while this one waited, the new file is opened and locked instead."""
    import fcntl

    while True:
        f = open(path, "rb")
        try:
            fcntl.flock(f, fcntl.LOCK_EX)
            if os.fstat(f.fileno()).st_ino == os.stat(path).st_ino:
                yield f
                return
        finally:
            f.close()


def _readable(path: str, force: bool, in_place: bool) -> str | None:
    """Why ``path`` cannot be edited (None when it can)."""
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        return "not a regular file (a folder, FIFO or device)"
    if in_place and not st.st_mode & 0o222 and not force:
        return f"the file is read-only (mode {stat.S_IMODE(st.st_mode):04o}); use --force to edit it anyway"
    return None


def run(argv: list[str]) -> int:
    path, name, key, values, out, force = _parse_set_args(argv)
    where = display_text(path)
    real = os.path.realpath(path)  # (a link is edited through: its target changes, the link stays)
    try:
        problem = _readable(real, force, out is None)
        if problem:
            print(f"{where}: error: {problem}", file=sys.stderr)
            return 1
        with _locked(real) as f:
            return _edit(f.read(), path, name, key, values, out or real)
    except OSError as e:
        print(read_error(path, e), file=sys.stderr)
        return 1


def _edit(data: bytes, path: str, name: str, key: str, values: list[str], target: str) -> int:
    """Edit the bytes read and write ``target`` (while the caller holds the lock)."""
    where = display_text(path)
    from mtlstudio.mtl.document import parse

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
    try:
        write_atomic(target, doc.write())
    except OSError as e:
        print(f"{display_text(target)}: error: cannot write: {e.strerror or e}", file=sys.stderr)
        return 1
    return 0


def add_parser(sub):
    return sub.add_parser("set", help="set one statement of one material (atomic, minimal diff)", add_help=False,
                          usage=SET_USAGE[len("usage: "):])
