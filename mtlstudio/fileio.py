"""Every file mtlstudio writes goes through here: atomic outputs, and the names they get.

* ``atomic_output(path)``: a temporary file in the same folder that becomes ``path`` by a rename
  only when the writing succeeded, so a reader sees the old file or the new one, never half of
  one, and a failed or interrupted write leaves nothing behind.  The new file gets the mode (and,
  where allowed, the owner) of the file it replaces, or what the user's umask gives (0644 under
  umask 022).  A symbolic link is written through (to its target, beside it); a FIFO, device or
  folder is refused.
* ``write_atomic(path, data)``: the same for bytes, synced to disk before the rename.
* ``safe_name`` / ``next_free`` / ``unique_names``: file names for material names.
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import unicodedata
from collections.abc import Iterator

from mtlstudio.mtl.lines import display_text

_WINDOWS_RESERVED = {"con", "prn", "aux", "nul", *(f"com{i}" for i in range(1, 10)), *(f"lpt{i}" for i in range(1, 10))}


def _mode_for(path: str) -> int:
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def output_path(path: str) -> str:
    """Where writing ``path`` goes: through a symbolic link to its target (the link stays a link);
    ``OSError`` for anything but a regular file or a new name (a FIFO, a device, a folder: as root,
    replacing ``/dev/null`` would be a disaster)."""
    if not path:
        raise FileNotFoundError(2, "no output file name (an empty path)")
    real = os.path.realpath(path) if os.path.islink(path) else path
    try:
        st = os.stat(real)
    except FileNotFoundError:
        return real
    if not stat.S_ISREG(st.st_mode):
        raise OSError(21 if stat.S_ISDIR(st.st_mode) else 1,
                      f"{path} is not a regular file (a folder, FIFO or device); mtlstudio writes regular files only")
    return real


@contextlib.contextmanager
def atomic_output(path: str, *, suffix: str | None = None, exclusive: bool = False) -> Iterator[str]:
    """Yield a temporary path beside ``path`` to write to; it replaces ``path`` when the block ends
    without an exception, and is removed otherwise.  ``suffix`` (default: ``path``'s extension)
    ends the temporary name, for writers that choose the format by extension.  ``exclusive``: it
    takes ``path`` only if nothing is there when it is done (``FileExistsError`` otherwise: two
    processes writing one name, the second refused, never one's file under the other's name)."""
    path = output_path(path)
    folder = os.path.dirname(os.path.abspath(path))
    ext = os.path.splitext(path)[1] if suffix is None else suffix
    try:
        tmp = _new_file(folder, "." + os.path.basename(path) + ".", ext or ".tmp")
    except FileNotFoundError:
        raise FileNotFoundError(2, f"cannot write {path}: the folder {folder} does not exist") from None
    except OSError as e:
        raise type(e)(e.errno, f"cannot write {path}: {e.strerror}") from None
    try:
        yield tmp
        os.chmod(tmp, _mode_for(path))
        _keep_owner(path, tmp)
        if exclusive:
            _place_new(tmp, path)
        else:
            os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _place_new(tmp: str, path: str) -> None:
    """``tmp`` under the name ``path``, atomically, only where that name is free: a hard link
    (``FileExistsError`` when taken), or where the file system has none, the name claimed
    exclusively and then replaced."""
    try:
        os.link(tmp, path)
        return
    except FileExistsError:
        raise FileExistsError(17, f"{os.path.basename(path)} exists (written meanwhile by another process)") from None
    except OSError:  # (no hard links here: FAT, some network file systems)
        pass
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0))
    os.close(fd)
    os.replace(tmp, path)


def _new_file(folder: str, prefix: str, suffix: str) -> str:
    """An empty file of a new name ``<prefix><random><suffix>`` in ``folder``, mode 0600, made
    as ``tempfile.mkstemp`` makes its files (exclusively, not through a link), without importing
    ``tempfile`` (and with it shutil, random, bz2, lzma: a share of a short convert's start-up;
    docs/benchmarks.md, design measurements)."""
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        name = os.path.join(folder, prefix + os.urandom(6).hex() + suffix)
        try:
            fd = os.open(name, flags, 0o600)
        except FileExistsError:
            continue
        os.close(fd)
        return name
    raise FileExistsError(17, f"no free temporary name in {folder}")


def remove_leftovers(outputs) -> None:
    """The temporary files and staging folders that writes of these outputs left beside them
    (``.<name>.*``: ``atomic_output`` and usdz staging), when a writer was stopped (Ctrl-C, a
    killed worker) before its own clean-up ran.  Call it only once nothing writes them any more.
    Each folder is listed once (a batch of 20,000 thumbnails in one folder: one listing)."""
    import shutil

    by_folder: dict[str, set[str]] = {}
    for out in outputs:
        by_folder.setdefault(os.path.dirname(os.path.abspath(out)), set()).add(os.path.basename(out))
    for folder, names in by_folder.items():
        try:
            entries = os.listdir(folder)
        except OSError:
            continue
        for entry in entries:
            if entry.startswith(".") and _left_by(entry, names):
                left = os.path.join(folder, entry)
                shutil.rmtree(left, ignore_errors=True) if os.path.isdir(left) else os.unlink(left)


def _left_by(entry: str, names: set[str]) -> bool:
    """Whether ``entry`` is ``.<name>.<anything>`` for one of ``names`` (names may hold dots)."""
    dot = entry.find(".", 1)
    while dot != -1:
        if entry[1:dot] in names:
            return True
        dot = entry.find(".", dot + 1)
    return False


def _keep_owner(path: str, tmp: str) -> None:
    """The new file gets the owner and group of the one it replaces, where this process may (root
    editing another user's file leaves it theirs)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    if (st.st_uid, st.st_gid) != (os.getuid(), os.getgid()):
        try:
            os.chown(tmp, st.st_uid, st.st_gid)
        except OSError:
            pass


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see ``atomic_output``), synced before the rename.

    The file's permission bits are kept when it already exists.
    """
    with atomic_output(path, suffix=".tmp") as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())


def safe_name(name: str) -> str:
    """A file-name-safe version of a material name: letters (any script), digits, ``. _ -``."""
    name = unicodedata.normalize("NFC", display_text(name))
    out = "".join(c if (c.isalnum() or c in "._-") else "_" for c in name).strip(" .")
    out = re.sub(r"_+", "_", out) or "material"
    if out.split(".")[0].lower() in _WINDOWS_RESERVED:
        out = "_" + out
    return cut_bytes(out[:120], NAME_BYTES)


#: the longest file-name stem made from a material name, in UTF-8 bytes: file systems allow 255
#: bytes a name, and the stem gets a "-2" suffix, an extension and a temporary prefix and suffix
NAME_BYTES = 180


def cut_bytes(text: str, limit: int) -> str:
    """``text`` cut to at most ``limit`` UTF-8 bytes, never within a character."""
    data = text.encode("utf-8", "surrogateescape")
    if len(data) <= limit:
        return text
    return data[:limit].decode("utf-8", "ignore")


def next_free(base: str, taken) -> str:
    """``base``, or ``base-2``, ``base-3``... the first not in ``taken`` (compared in lower case)."""
    cand, k = base, 2
    while cand.lower() in taken:
        cand = f"{base}-{k}"
        k += 1
    return cand


def unique_names(names: list[str]) -> tuple[list[str], list[str]]:
    """File names for ``names``, collisions resolved with -2, -3...; and notes about each collision
    (case-insensitive, so the output works on every file system)."""
    used: dict[str, str] = {}
    out, notes = [], []
    for n in names:
        base = safe_name(n)
        cand = next_free(base, used)
        if cand != base:
            notes.append(f"material '{display_text(n)}' is written as '{cand}' ('{base}' is taken by "
                         f"'{display_text(used[base.lower()])}')")
        used[cand.lower()] = n
        out.append(cand)
    return out, notes
