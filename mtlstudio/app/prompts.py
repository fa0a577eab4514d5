"""The editor's questions, as one value: the ``Prompt`` that is open (or None).  Only one can be
open at a time; each kind draws its own modal (``draw``): unsaved changes on quit, a file changed
on disk under our edits, discarding edits before New or Open, and a path to type (Save as, Open,
Export)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable

EXIT, RELOAD, DISCARD, PATH = "exit", "reload", "discard", "path"


@dataclass
class Prompt:
    kind: str  # EXIT | RELOAD | DISCARD | PATH
    then: Callable | None = None  # DISCARD: what runs once the edits are dropped; PATH: action(path) -> done
    title: str = ""  # PATH: the modal's title, its label and the path typed so far
    label: str = ""
    text: str = ""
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


def _modal(p: Prompt, title: str, text: str, buttons) -> None:
    """A modal question: ``text`` and a row of ``(label, action, closes)`` buttons."""
    from imgui_bundle import imgui

    if not p.opened:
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
    from imgui_bundle import imgui

    if not p.opened:
        imgui.open_popup(p.title)
        p.opened = True
    if imgui.begin_popup_modal(p.title, None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(p.label)
        imgui.set_next_item_width(520)
        _, p.text = imgui.input_text("##path", p.text)
        if imgui.button("OK") and p.text.strip():
            if p.then(os.path.abspath(os.path.expanduser(p.text.strip()))):
                imgui.close_current_popup()
                if editor.prompt is p:
                    editor.prompt = None
                if p.quit_after:
                    editor.quit_now()
                elif p.after is not None:
                    p.after()
        imgui.same_line()
        if imgui.button("Cancel"):
            editor.prompt = None
            imgui.close_current_popup()
        imgui.end_popup()
