"""Every file mtlstudio writes goes through here: atomic outputs, and the names they get.

* ``atomic_output(path)``: a temporary file in the same folder that becomes ``path`` by a rename
  only when the writing succeeded, so a reader sees the old file or the new one, never half of
  one, and a failed or interrupted write leaves nothing behind.  The new file gets the mode of
  the file it replaces, or what the user's umask gives (0644 under umask 022).
* ``write_atomic(path, data)``: the same for bytes, synced to disk before the rename.
* ``safe_name`` / ``next_free`` / ``unique_names``: file names for material names.
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import tempfile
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


@contextlib.contextmanager
def atomic_output(path: str, *, suffix: str | None = None) -> Iterator[str]:
    """Yield a temporary path beside ``path`` to write to; it replaces ``path`` when the block ends
    without an exception, and is removed otherwise.  ``suffix`` (default: ``path``'s extension)
    ends the temporary name, for writers that choose the format by extension."""
    folder = os.path.dirname(os.path.abspath(path))
    ext = os.path.splitext(path)[1] if suffix is None else suffix
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=ext or ".tmp", dir=folder)
    except FileNotFoundError:
        raise FileNotFoundError(2, f"cannot write {path}: the folder {folder} does not exist") from None
    except OSError as e:
        raise type(e)(e.errno, f"cannot write {path}: {e.strerror}") from None
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, _mode_for(path))
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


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
    return out[:120]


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
