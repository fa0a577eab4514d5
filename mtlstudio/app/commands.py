"""The editor's commands, one table: each row is a menu item and its shortcut, so the menus and
the keys can never disagree.  ``main.Editor`` draws the menus (``draw_menus``) and reads the keys
(``run_shortcuts``) by walking the rows; a row names the ``Editor`` method that runs it and,
where it may be greyed out, the one that says whether it can run now."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Command:
    name: str
    menu: str  # File, Edit, View
    label: str  # the menu item
    run: str  # the Editor method that runs it (a submenu: the method that draws it)
    shortcut: str = ""  # as the menu shows it
    keys: tuple = ()  # the chords that run it: each a tuple of key names ("ctrl", "shift", "z")
    enabled: str = ""  # the Editor method that says whether it can run now ("": always)
    separator: bool = False  # a separator above it
    submenu: bool = False  # ``run`` draws a submenu (Open Recent)
    inline: bool = False  # ``run`` draws its items in the menu itself (the windows, in View)
    typing_blocks: bool = False  # not while a text field has the keyboard (a plain key; Ctrl+C / Ctrl+V)


COMMANDS: tuple[Command, ...] = (
    Command("new", "File", "New", "cmd_new", "Ctrl+N", (("ctrl", "n"),)),
    Command("open", "File", "Open...", "cmd_open", "Ctrl+O", (("ctrl", "o"),)),
    Command("recent", "File", "Open Recent", "menu_recent", submenu=True),
    Command("save", "File", "Save", "save", "Ctrl+S", (("ctrl", "s"),), separator=True),
    Command("save_as", "File", "Save as...", "cmd_save_as"),
    Command("reload", "File", "Reload", "cmd_reload", enabled="has_file"),
    Command("export_usd", "File", "Export USD...", "cmd_export_usd", separator=True),
    Command("export_thumbnails", "File", "Export thumbnails...", "cmd_export_thumbnails"),
    Command("quit", "File", "Quit", "cmd_quit", separator=True),
    Command("undo", "Edit", "Undo", "cmd_undo", "Ctrl+Z", (("ctrl", "z"),), enabled="can_undo"),
    Command("redo", "Edit", "Redo", "cmd_redo", "Ctrl+Shift+Z", (("ctrl", "shift", "z"), ("ctrl", "y")),
            enabled="can_redo"),
    Command("copy", "Edit", "Copy the material", "cmd_copy", "Ctrl+C", (("ctrl", "c"),), enabled="has_material",
            separator=True, typing_blocks=True),
    Command("paste", "Edit", "Paste onto the material", "cmd_paste", "Ctrl+V", (("ctrl", "v"),),
            enabled="has_material", typing_blocks=True),
    Command("paste_new", "Edit", "Paste as a new material", "cmd_paste_new", "Ctrl+Shift+V",
            (("ctrl", "shift", "v"),), typing_blocks=True),
    Command("windows", "View", "", "menu_windows", inline=True),
    Command("frame", "View", "Frame the mesh", "cmd_frame", "F", (("f",),), typing_blocks=True),
    Command("large_preview", "View", "Large preview (the viewport alone)", "cmd_large_preview", "F11", (("f11",),)),
    Command("detach_preview", "View", "Preview in its own window (again: back)", "cmd_detach_preview", "Shift+F11",
            (("shift", "f11"),)),
    Command("ui_scale", "View", "UI scale", "menu_ui_scale", separator=True, submenu=True),
)
MENUS = tuple(dict.fromkeys(c.menu for c in COMMANDS))
BY_NAME = {c.name: c for c in COMMANDS}


def _chord(names: tuple):
    from imgui_bundle import imgui

    mods = {"ctrl": imgui.Key.mod_ctrl, "shift": imgui.Key.mod_shift, "alt": imgui.Key.mod_alt}
    chord = 0
    for n in names:
        chord |= mods[n] if n in mods else getattr(imgui.Key, n)
    return chord


def can_run(editor, c: Command) -> bool:
    return not c.enabled or bool(getattr(editor, c.enabled)())


def draw_menus(editor) -> None:
    """The menu bar's menus, from the table."""
    from imgui_bundle import imgui

    for menu in MENUS:
        if not imgui.begin_menu(menu):
            continue
        for c in (c for c in COMMANDS if c.menu == menu):
            if c.separator:
                imgui.separator()
            if c.inline:
                getattr(editor, c.run)()
            elif c.submenu:
                if imgui.begin_menu(c.label):
                    getattr(editor, c.run)()
                    imgui.end_menu()
            elif imgui.menu_item(c.label, c.shortcut, False, can_run(editor, c))[0]:
                getattr(editor, c.run)()
        imgui.end_menu()


def run_shortcuts(editor) -> None:
    """Run the command whose chord was pressed this frame (each chord of the table)."""
    from imgui_bundle import imgui

    typing = imgui.get_io().want_text_input
    for c in COMMANDS:
        for names in c.keys:
            if c.typing_blocks and typing:  # (the text field's own key: a letter, its copy and paste)
                continue
            if len(names) == 1:  # (a plain key: not with a modifier, Shift+F11 is not F11)
                io = imgui.get_io()
                pressed = not (io.key_ctrl or io.key_shift or io.key_alt) and imgui.is_key_pressed(_chord(names), False)
            else:
                pressed = imgui.is_key_chord_pressed(_chord(names))
            if pressed and can_run(editor, c):
                getattr(editor, c.run)()
                break
