"""The editor's questions, as one value: the ``Prompt`` that is open (or None).  Only one can be
open at a time; each kind draws its own modal (``draw``): unsaved changes on quit, a file changed
on disk under our edits, discarding edits before New or Open, a path to type or pick (Open, Save
as, Export, a texture: ``browser.py``), and a texture outside the library's folder (copy it
beside the library, or read outside for this library: ``outside.py``)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable

EXIT, RELOAD, DISCARD, PATH, OUTSIDE = "exit", "reload", "discard", "path", "outside"


@dataclass
class Prompt:
    kind: str  # EXIT | RELOAD | DISCARD | PATH | OUTSIDE
    then: Callable | None = None  # DISCARD: what runs once the edits are dropped; PATH: action(path) -> done
    title: str = ""  # PATH: the modal's title, its label and the path typed so far (OUTSIDE: the map, the file)
    label: str = ""
    text: str = ""
    accept: tuple = ()  # PATH: the file kinds the browser lists (empty: all)
    must: str = "new"  # PATH: "file" (it must exist), "new" (a file to write), "folder" (to write into)
    pane: object = None  # PATH: the browser (browser.Pane), made when the modal opens
    error: str = ""  # PATH: why the last OK did nothing
    quit_after: bool = False  # PATH: quit once the action is done (Save and quit of an untitled library)
    after: Callable | None = None  # PATH: what runs once the action is done (Save, then Open of an untitled one)
    opened: bool = False  # (the popup has been opened)


def draw(editor) -> None:
    """The open prompt's modal; its buttons close it (``editor.prompt = None``) or replace it."""
    p = editor.prompt
    if p is None:
        return
    name = editor.state.title
    if p.kind == EXIT:
        _modal(p, "Unsaved changes", f"{name} has unsaved changes.",
               [("Save and quit", editor.save_and_quit, True), ("Quit without saving", editor.quit_now, False),
                ("Cancel", editor.close_prompt, True)])
    elif p.kind == RELOAD:
        _modal(p, "Changed on disk", f"{name} changed on disk, and you have edits.",
               [("Reload (drop my edits)", editor.reload_dropping_edits, True),
                ("Keep my edits", editor.close_prompt, True)])
    elif p.kind == DISCARD:
        _modal(p, "Unsaved changes", f"{name} has unsaved changes.",
               [("Save them", editor.save_and_go_on, True), ("Discard them", editor.discard_and_go_on, True),
                ("Cancel", editor.close_prompt, True)])
    elif p.kind == PATH:
        _path(editor, p)
    elif p.kind == OUTSIDE:
        _modal(p, "Outside the library's folder",
               f"{os.path.basename(p.text)} is outside {editor.state.folder}:\nmtlstudio reads no file outside "
               "a library's folder unless told to.",
               [(f"Copy it beside the library ({_copy_name(p.text)})", editor.outside_copy, True),
                ("Read outside the folder for this library", editor.outside_read, True),
                ("Cancel", editor.close_prompt, True)])


def _copy_name(path: str) -> str:
    from mtlstudio.app.outside import TEXTURES

    return f"{TEXTURES}/{os.path.basename(path)}"


def _modal(p: Prompt, title: str, text: str, buttons) -> None:
    """A modal question: ``text`` and a row of ``(label, action, closes)`` buttons."""
    from imgui_bundle import imgui

    if not p.opened or not imgui.is_popup_open(title):  # (a question closed from outside comes back)
        imgui.open_popup(title)
        p.opened = True
    if imgui.begin_popup_modal(title, None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(text)
        for k, (label, action, closes) in enumerate(buttons):
            if k:
                imgui.same_line()
            if imgui.button(label):
                action()
                if closes:
                    imgui.close_current_popup()
        imgui.end_popup()


def _path(editor, p: Prompt) -> None:
    """The path field and the browser under it; OK (or Enter, or a double-click on a file) runs
    ``p.then(path)`` where the path can be used, else says why in red."""
    from imgui_bundle import imgui

    from mtlstudio.app.browser import Pane

    if p.opened and not imgui.is_popup_open(p.title):  # (closed from outside: Escape) -- cancelled
        editor.prompt = None
        return
    if not p.opened:
        imgui.open_popup(p.title)
        p.opened, p.pane = True, Pane()
    if imgui.begin_popup_modal(p.title, None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(p.label)
        imgui.set_next_item_width(640)
        entered, text = imgui.input_text("##path", p.text, imgui.InputTextFlags_.enter_returns_true)
        if text != p.text:
            p.text, p.error = text, ""
        picked = p.pane.draw(editor, p)
        if p.error:
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.35, 1.0), p.error)
        elif p.must == "new" and p.text.strip() and os.path.isfile(os.path.expanduser(p.text.strip())):
            imgui.text_colored(imgui.ImVec4(1.0, 0.8, 0.3, 1.0),
                               f"{os.path.basename(p.text.strip())} exists: OK replaces it")
        if imgui.button("OK") or entered or picked:
            _choose(editor, p)
        imgui.same_line()
        if imgui.button("Cancel"):
            editor.prompt = None
            imgui.close_current_popup()
        imgui.end_popup()


def _choose(editor, p: Prompt) -> None:
    from imgui_bundle import imgui

    from mtlstudio.app.browser import problem

    p.error = problem(p.text, p.must)
    if p.error:
        return
    if not p.then(os.path.abspath(os.path.expanduser(p.text.strip()))):
        p.error = editor.state.message or "not done"
        return
    imgui.close_current_popup()
    if editor.prompt is p:
        editor.prompt = None
    if p.quit_after:
        editor.quit_now()
    elif p.after is not None:
        p.after()
