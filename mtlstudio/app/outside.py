"""Textures outside the library's folder, in the editor.

mtlstudio reads no file outside an input's folder unless allowed (docs/security.md), so a map
that names ``../other/wood.jpg`` is not previewed.  The editor never leaves that silent: when the
artist picks or drops an image outside, it asks whether to copy it beside the library
(``textures/``) or to read outside the folder for this library; a library whose maps already
point outside says so in a banner with the same two choices.  The switch is remembered per
library in ``$XDG_CONFIG_HOME/mtlstudio/outside.json`` (the libraries allowed to read outside)."""

from __future__ import annotations

import filecmp
import os

from mtlstudio.app import recent

OUTSIDE_FILE = "outside.json"
TEXTURES = "textures"  # where copies go, beside the library


def leaves(folder: str, path: str) -> bool:
    """Whether ``path`` (absolute, or relative to ``folder``) lies outside ``folder``."""
    path = os.path.join(folder, path)
    try:
        rel = os.path.relpath(os.path.realpath(path), os.path.realpath(folder))
    except ValueError:  # (another drive)
        return True
    return rel == os.pardir or rel.startswith(os.pardir + os.sep) or os.path.isabs(rel)


def name_for(folder: str, path: str) -> str:
    """How the library names ``path``: relative to its folder, with ``/`` (absolute on another drive)."""
    try:
        return os.path.relpath(path, folder).replace(os.sep, "/")
    except ValueError:
        return os.path.abspath(path).replace(os.sep, "/")


def allowed(library: str | None) -> bool:
    """Whether this library was switched to read textures outside its folder."""
    return library is not None and os.path.abspath(library) in recent.read_list(OUTSIDE_FILE)


def remember(library: str | None, on: bool) -> None:
    if library is None:  # (an untitled library: for as long as it is open)
        return
    path = os.path.abspath(library)
    rest = [p for p in recent.read_list(OUTSIDE_FILE) if p != path]
    recent.write_list(OUTSIDE_FILE, ([path] if on else []) + rest)


def switch(state, on: bool) -> None:
    """Read textures outside the folder for this library (or stop), remembered."""
    state.read_outside = bool(on)
    remember(state.library.path, state.read_outside)
    state.message = ("this library reads textures outside its folder" if on else
                     "textures outside the library's folder are not read")


def copy_beside(folder: str, src: str) -> str:
    """Copy ``src`` into ``folder/textures/`` and return its name there (``textures/wood.jpg``):
    a file of that name with the same bytes is used as it is, one with other bytes is left alone
    and the copy takes a free name (``wood-2.jpg``)."""
    from mtlstudio.usd.staging import copy_file

    dest = os.path.join(folder, TEXTURES)
    os.makedirs(dest, exist_ok=True)
    stem, ext = os.path.splitext(os.path.basename(src))
    for n in range(1, 1000):
        name = f"{stem}{ext}" if n == 1 else f"{stem}-{n}{ext}"
        target = os.path.join(dest, name)
        if os.path.lexists(target):
            if os.path.isfile(target) and not os.path.islink(target) and filecmp.cmp(src, target, shallow=False):
                return f"{TEXTURES}/{name}"
            continue
        try:
            copy_file(src, target, exclusive=True)  # (only where the name is still free when done)
        except FileExistsError:
            continue
        return f"{TEXTURES}/{name}"
    raise OSError(17, f"no free name for {stem}{ext} in {dest}")


def outside_maps(state) -> list[tuple[int, str, str]]:
    """``(material index, map keyword, path)`` of each map whose file lies outside the library's
    folder and exists there (what copying would bring in)."""
    from mtlstudio.mtl import statements as st

    folder, out = state.folder, []
    for i, mat in enumerate(state.materials):
        for ln in mat.lines:
            if ln.key is None or ln.value is None or st.BY_KEYWORD[ln.key].form != st.MAP:
                continue
            path = ln.value.path
            if leaves(folder, path) and os.path.isfile(os.path.join(folder, path)):
                out.append((i, ln.key, path))
    return out


def copy_all(state) -> tuple[int, list[str]]:
    """Copy every map outside the folder beside the library and name the copies (one undo step):
    ``(maps renamed, what could not be copied)``."""
    found = outside_maps(state)
    if not found:
        return 0, []
    state.snapshot()
    done, failed = 0, []
    for i, key, path in found:
        try:
            name = copy_beside(state.folder, os.path.join(state.folder, path))
        except OSError as e:
            failed.append(f"{path}: {e.strerror or e}")
            continue
        mat = state.materials[i]
        tm = mat.get(key)
        mat.set(key, type(tm)(name, tm.options))
        done += 1
    return done, failed


__all__ = ["allowed", "copy_all", "copy_beside", "leaves", "name_for", "outside_maps", "remember", "switch"]
