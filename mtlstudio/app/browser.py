"""The editor's file browser: every path the editor asks for (Open, Save as, Export, a texture)
is typed or picked here.  A path field (type, or paste, a path), the folder it names listed
below it (folders first, then the files of the kinds asked for: libraries and models for Open,
images for a texture, with a thumbnail beside each image), Up, the recent folders, and an error
in red where the path cannot be used: Open and a texture need a file that exists (a new library
is File > New, or Save as), an export needs a folder that exists.

The listing is plain data (``listing``: tested without a window), read again when the folder
or its modification time changes; it skips hidden entries and is cut at ``MAX_ENTRIES``."""

from __future__ import annotations

import os
from dataclasses import dataclass

from mtlstudio import kinds

MAX_ENTRIES = 2000
THUMB = 48  # the image thumbnails' size, in pixels


@dataclass(frozen=True)
class Listing:
    folder: str
    folders: tuple[str, ...]  # names
    files: tuple[str, ...]  # names, of the kinds asked for
    cut: bool = False  # more than MAX_ENTRIES: the rest not listed
    error: str = ""  # the folder cannot be read (why)


def listing(folder: str, accept: tuple[str, ...] = ()) -> Listing:
    """The folders and the files of the kinds ``accept`` (every file where empty) in ``folder``,
    sorted, hidden entries left out."""
    try:
        entries = sorted(os.scandir(folder), key=lambda e: e.name.lower())
    except OSError as e:
        return Listing(folder, (), (), False, e.strerror or str(e))
    folders, files = [], []
    for e in entries:
        if e.name.startswith("."):
            continue
        try:
            is_dir = e.is_dir()
        except OSError:
            continue
        if is_dir:
            folders.append(e.name)
        elif not accept or kinds.suffix_kind(e.name) in accept:
            files.append(e.name)
    cut = len(folders) + len(files) > MAX_ENTRIES
    return Listing(folder, tuple(folders[:MAX_ENTRIES]), tuple(files[:max(0, MAX_ENTRIES - len(folders))]), cut)


def folder_of(text: str) -> str:
    """The folder a typed path shows: itself where it is a folder, else the folder it is in (up
    to the nearest one that exists)."""
    path = os.path.abspath(os.path.expanduser(text.strip() or "."))
    if os.path.isdir(path):
        return path
    cur = os.path.dirname(path)
    while cur and not os.path.isdir(cur) and os.path.dirname(cur) != cur:
        cur = os.path.dirname(cur)
    return cur or os.sep


def problem(text: str, must: str) -> str:
    """Why the typed path cannot be used ("": it can): ``must`` is "file" (it must exist), "new"
    (a file to write: its folder must exist, and it must not be a folder) or "folder" (a folder
    to write into: it may not exist yet, its parent must)."""
    if not text.strip():
        return "type a path or pick a file"
    path = os.path.abspath(os.path.expanduser(text.strip()))
    if must == "file":
        if os.path.isdir(path):
            return f"{os.path.basename(path) or path} is a folder: pick a file in it"
        if not os.path.exists(path):
            return f"{os.path.basename(path)} does not exist (File > New makes a new library)"
        if not os.path.isfile(path):
            return f"{os.path.basename(path)} is not a regular file"
        return ""
    if must == "folder":
        if os.path.exists(path) and not os.path.isdir(path):
            return f"{os.path.basename(path)} is a file, not a folder"
        return "" if os.path.isdir(os.path.dirname(path)) else f"{os.path.dirname(path)} does not exist"
    if os.path.isdir(path):
        return f"{os.path.basename(path) or path} is a folder: type a file name"
    return "" if os.path.isdir(os.path.dirname(path)) else f"the folder {os.path.dirname(path)} does not exist"


def recent_folders(current: str) -> list[str]:
    """The library's folder, then the folders of the recent files, then home (those that exist)."""
    from mtlstudio.app import recent

    out = [current] + [os.path.dirname(p) for p in recent.load()] + [os.path.expanduser("~")]
    return [f for f in dict.fromkeys(os.path.abspath(f) for f in out) if os.path.isdir(f)]


class Pane:
    """The browser drawn inside a prompt's modal (``prompts._path``); ``p`` is the Prompt, whose
    ``text`` is the path field."""

    def __init__(self):
        self.shown: Listing | None = None
        self.stamp = None  # (folder, its mtime) the listing was read at

    def current(self, folder: str, accept) -> Listing:
        try:
            stamp = (folder, os.stat(folder).st_mtime_ns, accept)
        except OSError:
            stamp = (folder, None, accept)
        if stamp != self.stamp:
            self.shown, self.stamp = listing(folder, accept), stamp
        return self.shown

    @staticmethod
    def _row(editor, p, folder: str, name: str, is_folder: bool, images: bool) -> bool:
        """One row: a folder (a click enters it) or a file (a click picks it, a double-click chooses it)."""
        from imgui_bundle import imgui

        path = os.path.join(folder, name)
        height = THUMB if images else 0
        if is_folder:
            if images:
                imgui.dummy(imgui.ImVec2(THUMB, THUMB))
                imgui.same_line()
            if imgui.selectable(f"[{name}]##d", False, 0, imgui.ImVec2(0, height))[0]:
                p.text = path + os.sep
            return False
        if images:
            editor.file_thumbnail(path, THUMB)
            imgui.same_line()
        flags = imgui.SelectableFlags_.allow_double_click
        if imgui.selectable(name, os.path.abspath(p.text.strip() or ".") == path, flags, imgui.ImVec2(0, height))[0]:
            p.text = path
            return imgui.is_mouse_double_clicked(0)
        return False

    def draw(self, editor, p) -> bool:
        """The listing under the path field; True when a file was double-clicked (choose it)."""
        from imgui_bundle import imgui

        folder = folder_of(p.text)
        ls = self.current(folder, p.accept)
        if imgui.button("Up") and os.path.dirname(folder) != folder:
            p.text = os.path.dirname(folder) + os.sep
        imgui.same_line()
        imgui.set_next_item_width(360)
        if imgui.begin_combo("recent folders", folder):
            for f in recent_folders(editor.state.folder):
                if imgui.selectable(f, f == folder)[0]:
                    p.text = f + os.sep
            imgui.end_combo()
        chosen = False
        imgui.begin_child("listing", imgui.ImVec2(640, 320), imgui.ChildFlags_.borders)
        if ls.error:
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.35, 1.0), f"cannot list {folder}: {ls.error}")
        images = kinds.IMAGE in p.accept
        rows = [(name, True) for name in ls.folders] + [(name, False) for name in ls.files]
        # only the rows in view are made (and only their thumbnails read): a folder may hold thousands
        clipper = imgui.ListClipper()
        clipper.begin(len(rows), (THUMB if images else imgui.get_text_line_height()) + imgui.get_style().item_spacing.y)
        while clipper.step():
            for name, is_folder in rows[clipper.display_start:clipper.display_end]:
                chosen |= self._row(editor, p, folder, name, is_folder, images)
        clipper.end()
        if ls.cut:
            imgui.text_disabled(f"(only the first {MAX_ENTRIES} entries are listed: type the name)")
        imgui.end_child()
        return chosen


__all__ = ["Listing", "Pane", "folder_of", "listing", "problem", "recent_folders"]
