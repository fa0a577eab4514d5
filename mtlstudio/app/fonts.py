"""Material names in any script, as text: the editor's font covers Latin, Greek and Cyrillic;
a name in another script (Hebrew, Arabic, Armenian, CJK...) gets a system font that covers it,
found through fontconfig (``fc-list :charset=...``) and merged into the editor's font before the
next frame.  A character no installed font covers is shown as its code (``\\u05e2``), never as a
box or "?" -- the name is still readable and searchable as the file spells it.

``Fonts.want(texts)`` notes the characters a frame is about to show; ``Fonts.before_frame()``
(outside ImGui's frame, as the atlas requires) looks them up once each and merges the fonts
found.  Lookups are cached per character; at most ``MAX_FONTS`` fonts are merged."""

from __future__ import annotations

import shutil
import subprocess

MAX_FONTS = 8
LOOKUP_SECONDS = 3.0


def font_files_for(chars: str) -> list[str]:
    """Font files fontconfig lists as covering every one of ``chars`` (regular styles first)."""
    exe = shutil.which("fc-list")
    if exe is None or not chars:
        return []
    pattern = ":charset=" + " ".join(f"{ord(c):x}" for c in chars)
    try:
        out = subprocess.run([exe, pattern, "file", "style"], capture_output=True, text=True,
                             timeout=LOOKUP_SECONDS).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    found = []
    for line in out.splitlines():
        path, _, style = line.partition(":")
        if path.lower().endswith((".ttf", ".otf", ".ttc")):
            plain = any(w in style for w in ("Regular", "Book", "Normal")) or not style.strip()
            found.append((not plain, "Bold" in style or "Italic" in style or "Oblique" in style, len(path), path))
    return [p for *_, p in sorted(found)]


def shown(text: str, has_glyph) -> str:
    """``text`` with each character ``has_glyph`` says the font lacks written as its code."""
    return "".join(c if c.isascii() or has_glyph(ord(c)) else f"\\u{ord(c):04x}" if ord(c) < 0x10000
                   else f"\\U{ord(c):08x}" for c in text)


class Fonts:
    """The editor's fonts: what a frame asked for, and the system fonts merged for it."""

    def __init__(self):
        self.asked: set[str] = set()  # characters a frame showed that the font lacked
        self.looked: set[str] = set()  # characters already looked up (found or not)
        self.merged: list[str] = []  # font files merged, in order
        self.cache: dict = {}

    def _has(self, code: int) -> bool:
        from imgui_bundle import imgui

        return imgui.get_font().is_glyph_in_font(code)

    def text(self, name: str) -> str:
        """``name`` as the list and the inspector show it this frame (see ``shown``); the
        characters the font lacks are noted for ``before_frame``."""
        hit = self.cache.get(name)
        if hit is not None:
            return hit
        out = shown(name, self._has)
        if out != name:
            self.asked.update(c for c in name if not c.isascii() and not self._has(ord(c)) and c not in self.looked)
        else:
            self.cache[name] = out  # (fully covered: stays so)
        return out

    def before_frame(self) -> bool:
        """Look up the characters noted and merge the fonts that cover them (True: merged one)."""
        todo = sorted(self.asked - self.looked)
        self.asked.clear()
        if not todo or len(self.merged) >= MAX_FONTS:
            return False
        self.looked.update(todo)
        added = False
        for c in todo:
            if self._has(ord(c)):
                continue
            files = [f for f in font_files_for(c) if f not in self.merged]
            if files:
                added |= self._merge(files[0])
        if added:
            self.cache.clear()
        return added

    def _merge(self, path: str) -> bool:
        from imgui_bundle import imgui

        cfg = imgui.ImFontConfig()
        cfg.merge_mode = True  # (into the editor's font: its glyphs first, these where it has none)
        try:
            imgui.get_io().fonts.add_font_from_file_ttf(path, imgui.get_style().font_size_base or 16.0, cfg)
        except Exception:  # (a font file the loader refuses: none merged)
            return False
        self.merged.append(path)
        return True


__all__ = ["Fonts", "font_files_for", "shown"]
