"""The lossless MTL document model.

``parse(data)`` keeps every byte: the text is decoded as UTF-8 with
``surrogateescape`` (so Latin-1 or Shift-JIS bytes survive), a BOM and every
line ending (LF, CRLF, CR, mixed, none at the end) are kept, and each logical
line (``\\``-continued physical lines joined) is one ``Line`` node holding its
exact raw text.  ``Document.write()`` concatenates the nodes, so
``parse(data).write() == data`` for any bytes.

``Material`` is a typed view over the nodes of one ``newmtl`` block.  Editing
a value re-renders that one node, keeping its indentation, keyword spelling,
separator, trailing blanks, inline comment and line ending.

This module never opens files and never imports a renderer or exporter.
"""

from __future__ import annotations

from mtlstudio.mtl import diagnostics as dg
from mtlstudio.mtl import statements as st
from mtlstudio.mtl import values as vl
from mtlstudio.mtl.lines import (BLANK, COMMENT, COMMENT_INFO, EOLS, STATEMENT, WS, Line, display_text,
                                 index_blocks, make_line, no_gc, parse_general, parse_lf, physical_lines)

__all__ = ["BLANK", "COMMENT", "STATEMENT", "Document", "EditError", "Line", "Material", "display_text", "no_gc",
           "parse"]


class EditError(ValueError):
    """An edit that was refused (unknown key, bad value, wrong arity...)."""


def _breaks(raw: str) -> int:
    """The line breaks in a line's text (LF, CR or CRLF; a ``\\`` continuation holds several)."""
    return raw.count("\n") + raw.count("\r") - raw.count("\r\n")


class Document:
    """A parsed MTL file.  ``write()`` gives back the exact bytes."""

    def __init__(self, lines: list[Line], *, bom: str = "", eol: str = "\n", binary_at=None, blocks=None):
        self.lines = lines
        self.bom = bom
        self.eol = eol
        self.binary_at = binary_at  # (line, col) of the first NUL byte, or None
        self._blocks = blocks  # [(newmtl line, its statement lines)], in file order (None: not built yet)
        self._statements = None  # id(newmtl line) -> its statement lines

    # -- reading ----------------------------------------------------------
    def write(self) -> bytes:
        return self.text().encode("utf-8", "surrogateescape")

    def text(self) -> str:
        return self.bom + "".join(ln.raw for ln in self.lines)

    @property
    def materials(self) -> list["Material"]:
        # fresh views each time: a cached list would make a doc <-> view
        # reference cycle, and a large document would then wait for the GC
        with no_gc():
            return [Material(self, head) for head, _ in self.blocks()]

    def blocks(self) -> list[tuple[Line, list[Line]]]:
        """``(newmtl line, its statement lines)`` pairs in file order, for fast whole-file passes."""
        if self._blocks is None:
            self._blocks = index_blocks(self.lines)
        return self._blocks

    def _statements_of(self, head: Line) -> list[Line]:
        if self._statements is None:
            self._statements = {id(h): lines for h, lines in self.blocks()}
        try:
            return self._statements[id(head)]
        except KeyError:
            raise EditError("this material is no longer in the document") from None

    def material(self, name: str) -> "Material":
        """The first material called ``name`` (exact name, or its Latin-1 reading)."""
        for m in self.materials:
            if m.name == name or m.display_name == name:
                return m
        raise KeyError(name)

    def __contains__(self, name: str) -> bool:
        try:
            self.material(name)
        except KeyError:
            return False
        return True

    def names(self) -> list[str]:
        return [m.name for m in self.materials]

    # -- structural edits -----------------------------------------------
    def _changed(self):
        n = 1
        for ln in self.lines:
            ln.lineno = n
            n += _breaks(ln.raw)
        self._blocks = None
        self._statements = None

    def _ends_with_eol(self) -> bool:
        return not self.lines or self.lines[-1].raw.endswith(EOLS)

    def _fix_final_eol(self, had_final_eol: bool):
        """After an edit, keep the file's 'no newline at end of file' style."""
        if self.lines:
            last = self.lines[-1]
            if had_final_eol and not last.raw.endswith(EOLS):
                last.raw += self.eol
            elif not had_final_eol and last.raw.endswith(EOLS):
                last.raw = last.raw[: len(last.raw) - len(last.eol)]
                if not last.raw:
                    self.lines.pop()
                    self._fix_final_eol(had_final_eol)

    def _insert_lines(self, index: int, new: list[Line]):
        """Insert ``new`` (each ending with an eol) before ``lines[index]``."""
        had = self._ends_with_eol()
        if index > 0 and not self.lines[index - 1].raw.endswith(EOLS):
            self.lines[index - 1].raw += self.eol
        self.lines[index:index] = new
        self._fix_final_eol(had)
        self._changed()

    def add_material(self, name: str) -> "Material":
        """Append ``newmtl name`` at the end of the file, after a blank line."""
        _check_name(name)
        new = [make_line(f"newmtl {name}{self.eol}", 0)]
        if self.lines and self.lines[-1].kind != BLANK:
            new.insert(0, make_line(self.eol, 0))
        self._insert_lines(len(self.lines), new)
        return self.materials[-1]

    def block_range(self, mat: "Material") -> tuple[int, int]:
        """Index range of the material's own lines: from its newmtl to the next
        newmtl, less a run of comments glued to the next newmtl (they describe
        the next material)."""
        start = self.lines.index(mat.head)
        end = start + 1
        n = len(self.lines)
        while end < n and self.lines[end].key != "newmtl":
            end += 1
        if end < n:
            k = end
            while k > start + 1 and self.lines[k - 1].kind == COMMENT:
                k -= 1
            end = k
        return start, end

    def remove_material(self, mat: "Material") -> None:
        """Delete the material's block, with the comments glued above its newmtl
        (not the file's header comments)."""
        had = self._ends_with_eol()
        start, end = self.block_range(mat)
        k = start
        while k > 0 and self.lines[k - 1].kind == COMMENT:
            k -= 1
        if k > 0:
            start = k
        if end == len(self.lines):  # the last material: its separating blank lines go too
            while start > 0 and self.lines[start - 1].kind == BLANK:
                start -= 1
        del self.lines[start:end]
        self._fix_final_eol(had)
        self._changed()

    def duplicate_material(self, mat: "Material", new_name: str) -> "Material":
        """Copy the material's block right after it, under ``new_name``."""
        _check_name(new_name)
        start, end = self.block_range(mat)
        copies = [make_line(ln.raw, 0) for ln in self.lines[start:end]]
        if not copies[-1].raw.endswith(EOLS):
            copies[-1].raw += self.eol
        self._insert_lines(end, copies)
        new = next(m for m in self.materials if m.head is copies[0])
        new.rename(new_name)
        return new


def _checked(content: str, eol: str, key: str, text: str) -> Line:
    """The edited line, if it reads back as exactly the statement asked for: one line (no line
    break, no ``\\`` that would join the next), the same statement, the same value (a ``#`` that
    would start a comment, a value the fast reader sees otherwise...).  Else ``EditError``."""
    if "\n" in text or "\r" in text or "\0" in text or content.rstrip(WS).endswith("\\"):
        raise EditError(f"{key}: {text!r} is not one line (line breaks, NUL or a trailing \\)")
    new = make_line(content + eol, 0)
    row = st.BY_KEYWORD[key]
    if row.form == st.NAME:
        want = text
    else:
        want, _ = vl.parse_value(row, text)
    if new.key != key or new.value != want:
        raise EditError(f"{key}: {text!r} would not read back as the value written (a '#' starts a comment)")
    return new


def _check_name(name: str):
    if not name or name != name.strip(WS) or "\n" in name or "\r" in name:
        raise EditError(f"invalid material name {name!r}: it must be non-empty, one line, without "
                        "leading or trailing blanks")


class Material:
    """A typed view over one ``newmtl`` block of a ``Document``.

    Values are read with ``mat["Kd"]`` / ``mat.get("Kd")`` (any spelling or
    case of the keyword) and edited with ``mat.set("Kd", (1, 0, 0))``,
    ``mat.set_text("map_Kd", "-s 2 2 wood.png")`` and ``mat.remove("Ks")``.
    """

    __slots__ = ("doc", "head")

    def __init__(self, doc: Document, head: Line):
        self.doc = doc
        self.head = head  # the newmtl line; edits keep its identity

    @property
    def lines(self) -> list[Line]:
        """Its statement lines (known and unknown), in file order; always current."""
        return self.doc._statements_of(self.head)

    def __repr__(self):
        return f"Material({self.name!r}, line {self.line})"

    def __eq__(self, other):
        return isinstance(other, Material) and other.doc is self.doc and other.head is self.head

    def __hash__(self):
        return hash((id(self.doc), id(self.head)))

    @property
    def name(self) -> str:
        return self.head.value if self.head.value is not None else ""

    @property
    def display_name(self) -> str:
        """The name as text: UTF-8 when it is, else read as Latin-1."""
        return display_text(self.name)

    @property
    def line(self) -> int:
        return self.head.lineno

    # -- reading --------------------------------------------------------
    def find_line(self, key: str) -> Line | None:
        """The line that sets ``key`` (the last one, as look-ups read it), or None."""
        row = _row(key)
        found = None
        for ln in self.lines:
            if ln.key == row.keyword:
                found = ln
        return found

    def get(self, key: str, default=None):
        ln = self.find_line(key)
        return default if ln is None or ln.value is None else ln.value

    def __getitem__(self, key: str):
        ln = self.find_line(key)
        if ln is None or ln.value is None:
            raise KeyError(key)
        return ln.value

    def __contains__(self, key: str) -> bool:
        return self.find_line(key) is not None

    def keys(self) -> list[str]:
        """Canonical keys of the known statements present, in file order, once each."""
        seen = []
        for ln in self.lines:
            if ln.key and ln.key not in seen:
                seen.append(ln.key)
        return seen

    def unknown_statements(self) -> list[Line]:
        return [ln for ln in self.lines if ln.key is None and ln.kind == STATEMENT]

    @property
    def opacity(self) -> float:
        """Effective opacity: ``d``, else ``1 - Tr`` (``Tr 1`` on illum 0-2 is opaque)."""
        from mtlstudio.mtl.semantics import effective_opacity

        return effective_opacity(self)[0]

    # -- editing --------------------------------------------------------
    def set(self, key: str, value) -> Line:
        """Set a statement from a Python value (numbers, tuples, ``Color``, ``TextureMap``...)."""
        row = _row(key)
        if row.form == st.NAME:
            raise EditError("use Material.rename to change the name")
        try:
            text = vl.render_value(row, value)
        except (TypeError, ValueError) as e:
            raise EditError(f"{row.keyword}: cannot write {value!r}: {e}") from None
        return self.set_text(key, text)

    def set_text(self, key: str, text: str, *, as_written: bool = False) -> Line:
        """Set a statement from value text; refused (``EditError``) if the text has errors.

        An existing statement keeps its spelling and layout; a new one is
        inserted after the material's last statement.  A map's options are written in canonical
        form (order, shortest numbers, defaults dropped) unless ``as_written`` (text a file once
        held, given back as it was).
        """
        row = _row(key)
        value, problems = vl.parse_value(row, text)
        errors = [p for p in problems if dg.CODES[p[0]][0] == dg.ERROR]
        if errors:
            raise EditError(errors[0][1])
        if value is None:  # (a warning that leaves nothing to use: numbers where a file is expected)
            raise EditError(problems[0][1] if problems else f"{row.keyword}: no value in {text!r}")
        if as_written:
            pass
        elif value is not None and row.form == st.MAP and not any(p[0] == "unknown-option" for p in problems):
            text = vl.render_value(row, value)  # canonical: options in order, shortest numbers
        elif value is not None and row.form != st.NAME:  # the form as given, numbers in shortest form
            text = vl.normalize_numbers(text)
        ln = self.find_line(key)
        if ln is not None:
            self._rerender(ln, text)
            return ln
        return self._insert(row, text)

    def rename(self, new_name: str) -> None:
        """Give the material another name; refused (``EditError``) when another material has it."""
        _check_name(new_name)
        if any(m.name == new_name and m != self for m in self.doc.materials):
            raise EditError(f"a material named {new_name!r} exists already")
        self._rerender(self.head, new_name)

    def remove(self, key: str) -> bool:
        """Delete every line of the statement ``key``; False if there was none."""
        row = _row(key)
        doomed = [ln for ln in self.lines if ln.key == row.keyword]
        if not doomed:
            return False
        doc = self.doc
        had = doc._ends_with_eol()
        for ln in doomed:
            del doc.lines[doc.lines.index(ln)]
        doc._fix_final_eol(had)
        doc._changed()
        return True

    def append_verbatim(self, text: str) -> Line:
        """Put a statement mtlstudio does not know after the material's last line, exactly as
        given (USD -> MTL brings back what the export kept); one line, or ``EditError``."""
        if "\n" in text or "\r" in text or "\0" in text or text.rstrip(WS).endswith("\\"):
            raise EditError(f"{text!r}: a statement is one line (no line break, NUL or trailing \\)")
        doc = self.doc
        anchor = self.lines[-1] if self.lines else self.head
        new = make_line(text + doc.eol, 0)
        if new.key == "newmtl":
            raise EditError(f"{text!r} would start another material")
        doc._insert_lines(doc.lines.index(anchor) + 1, [new])
        return new

    def _rerender(self, ln: Line, text: str):
        indent, kw, sep, _old, trail, comment, eol = ln.split_layout()
        if not sep:
            sep = " "
        new = _checked(indent + kw + sep + text + trail + comment, eol, ln.key, text)
        breaks = _breaks(ln.raw)
        # keep the node's identity so views stay valid
        for slot in Line.__slots__:
            if slot != "lineno":
                setattr(ln, slot, getattr(new, slot))
        if _breaks(ln.raw) != breaks:  # (the same line breaks: line numbers and blocks stay as they are,
            self.doc._changed()  # and a slider dragged over a library of thousands renumbers nothing)

    def _insert(self, row: st.Statement, text: str) -> Line:
        """Insert a new statement after the material's last statement (before
        trailing blank lines and comments), indented like its first statement."""
        doc = self.doc
        anchor = self.lines[-1] if self.lines else self.head
        indent = self.lines[0].split_layout()[0] if self.lines else ""
        new = _checked(f"{indent}{row.keyword} {text}", doc.eol, row.keyword, text)
        doc._insert_lines(doc.lines.index(anchor) + 1, [new])
        return new


def _row(key: str) -> st.Statement:
    row = st.lookup(key)
    if row is None:
        raise EditError(f"unknown statement '{key}'")
    return row


#: NUL bytes from which a file is binary (a PNG named .mtl), not text with a stray one (or one per
#: thousand characters, whichever is more), or any when it starts as an image, a USD crate or a zip does
BINARY_NULS = 8


def _binary_head(text: str) -> bool:
    """The file starts as an image, a USD crate or a zip does (a PNG named .mtl)."""
    from mtlstudio import kinds

    head = text[:64].encode("utf-8", "surrogateescape")
    return head.startswith(b"PK\x03\x04") or kinds.sniff(head) in (kinds.IMAGE, kinds.USD)


def parse(data: bytes | str) -> Document:
    """Parse MTL bytes (or text) into a lossless ``Document``.  Never raises."""
    if isinstance(data, (bytes, bytearray, memoryview)):
        text = bytes(data).decode("utf-8", "surrogateescape")
    else:
        text = data
    bom = ""
    if text.startswith("\ufeff"):
        bom, text = "\ufeff", text[1:]
    crlf = text.count("\r\n")
    lf = text.count("\n") - crlf
    cr = text.count("\r") - crlf
    eol = max((lf, "\n"), (crlf, "\r\n"), (cr, "\r"))[1] if (lf or crlf or cr) else "\n"

    binary_at = None
    nul = text.find("\0")
    nuls = text.count("\0") if nul >= 0 else 0
    if nuls and nuls < max(BINARY_NULS, len(text) // 1000) and not _binary_head(text):
        # a text file with a stray NUL byte or two (a broken copy): those lines are skipped (kept)
        lines = parse_general(physical_lines(text))
        for ln in lines:
            if "\0" in ln.raw:
                ln.info = COMMENT_INFO
        return Document(lines, bom=bom, eol=eol)
    if nul >= 0:
        # a binary file: keep the bytes, read nothing
        phys = physical_lines(text)
        lines = []
        offset = 0
        for n, raw in enumerate(phys, 1):
            if binary_at is None and offset + len(raw) > nul:
                binary_at = (n, nul - offset + 1)
            offset += len(raw)
            lines.append(Line(raw, n, COMMENT_INFO))
        return Document(lines, bom=bom, eol=eol, binary_at=binary_at)

    with no_gc():
        if "\r" not in text and "\\\n" not in text and not text.endswith("\\"):
            lines, blocks = parse_lf(text)
        else:
            lines, blocks = parse_general(physical_lines(text)), None
    return Document(lines, bom=bom, eol=eol, blocks=blocks)
