"""Texture path resolution, with containment in one place.

A parser never opens files; whoever needs a texture asks a resolver.  The
file resolver

* treats ``\\`` as a path separator (for the look-up only: the MTL text is
  never changed), so ``.\\wal67ar_small.jpg`` is found;
* refuses paths that leave the MTL's folder -- absolute paths, drive letters,
  ``../`` escapes and symbolic links that point outside -- without touching
  them, unless ``allow_outside`` is set;
* accepts only regular files (never a folder, FIFO or device);
* falls back to a case-insensitive match (Windows-authored files often say
  ``TEX.JPG`` for ``tex.jpg``) and says so.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass

OK, MISSING, OUTSIDE, NOT_FILE, CASE = "ok", "missing", "outside", "not-file", "case"

#: the largest input file mtlstudio reads (MTL, OBJ, a library): a sane default against /dev/zero and
#: runaway files; ``MTLSTUDIO_MAX_FILE_MB`` in the environment raises it
MAX_FILE_BYTES = int(float(os.environ.get("MTLSTUDIO_MAX_FILE_MB", "512")) * 2 ** 20)


def read_input(path: str) -> bytes:
    """The bytes of an input file: a regular file (never a FIFO, device or folder, which could hang
    or never end) of at most ``MAX_FILE_BYTES``.  Raises ``OSError`` saying which limit it hit."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # (a FIFO opened to be looked at, not waited on)
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise OSError(22, "not a regular file (a folder, FIFO or device): not read")
        if st.st_size > MAX_FILE_BYTES:
            raise OSError(27, f"{st.st_size / 2 ** 20:.1f} MB is over the {MAX_FILE_BYTES / 2 ** 20:g} MB limit "
                              "(MTLSTUDIO_MAX_FILE_MB raises it)")
        return f.read(MAX_FILE_BYTES + 1)


#: what a status means, in a few words (for messages)
STATUS_TEXT = {MISSING: "file not found", OUTSIDE: "path leaves the MTL's folder (not read)",
               NOT_FILE: "not a regular file"}

_DRIVE = re.compile(r"[A-Za-z]:[/\\]")


@dataclass(frozen=True)
class Resolution:
    status: str  # ok | case | missing | outside | not-file
    name: str  # as written in the MTL
    path: str | None  # the file to read (for ok and case)

    @property
    def found(self) -> bool:
        return self.status in (OK, CASE)


class FileResolver:
    """Resolve texture names against a folder (the MTL's folder)."""

    def __init__(self, root: str, *, allow_outside: bool = False):
        self.root = os.path.abspath(root)
        self.real_root = os.path.realpath(self.root)
        self.allow_outside = allow_outside
        self._cache: dict[str, Resolution] = {}
        self._listing: dict[str, dict[str, str]] = {}

    def resolve(self, name: str) -> Resolution:
        r = self._cache.get(name)
        if r is None:
            r = self._cache[name] = self._resolve(name)
        return r

    def read_bytes(self, name: str) -> bytes:
        r = self.resolve(name)
        if not r.found:
            raise FileNotFoundError(f"{name}: {r.status}")
        with open(r.path, "rb") as f:
            return f.read()

    # -------------------------------------------------------------------
    def _inside(self, real: str) -> bool:
        return real == self.real_root or real.startswith(self.real_root.rstrip(os.sep) + os.sep)

    def _resolve(self, name: str) -> Resolution:
        rel = name.replace("\\", "/")
        absolute = rel.startswith("/") or bool(_DRIVE.match(name))
        if absolute:
            if not self.allow_outside or _DRIVE.match(name):
                return Resolution(OUTSIDE, name, None)
            cand = os.path.normpath(rel)
        else:
            cand = os.path.normpath(os.path.join(self.root, rel))
            if not self.allow_outside and not (cand == self.root or cand.startswith(self.root + os.sep)):
                return Resolution(OUTSIDE, name, None)
        status, path = self._stat(cand)
        if status == MISSING and not absolute:
            found = self._case_insensitive(rel)
            if found is not None:
                status2, path2 = self._stat(found)
                if status2 == OK:
                    return Resolution(CASE, name, path2)
        return Resolution(status, name, path)

    def _stat(self, cand: str):
        real = os.path.realpath(cand)
        if not self.allow_outside and not self._inside(real):
            return OUTSIDE, None
        try:
            s = os.stat(real)
        except (OSError, ValueError):
            return MISSING, None
        if not stat.S_ISREG(s.st_mode):
            return NOT_FILE, None
        return OK, real

    def _case_insensitive(self, rel: str) -> str | None:
        cur = self.root
        for part in [p for p in rel.split("/") if p not in ("", ".")]:
            if part == "..":
                cur = os.path.dirname(cur)
                continue
            if not self.allow_outside and not self._inside(os.path.realpath(cur)):
                return None  # (a folder, or a link to one, outside: not even listed)
            listing = self._listing.get(cur)
            if listing is None:
                try:
                    listing = {e.lower(): e for e in os.listdir(cur)}
                except OSError:
                    listing = {}
                self._listing[cur] = listing
            hit = listing.get(part.lower())
            if hit is None:
                return None
            cur = os.path.join(cur, hit)
        return cur
