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

import re

from . import diagnostics as dg
from . import statements as st
from . import values as vl

BLANK, COMMENT, STATEMENT = "blank", "comment", "statement"

_PHYS = re.compile(r"[^\r\n]*(?:\r\n|[\r\n])|[^\r\n]+")
_WS = " \t\v\f"
_EOLS = ("\n", "\r")


class EditError(ValueError):
    """An edit that was refused (unknown key, bad value, wrong arity...)."""


class Line:
    """One logical line: its raw text (with line ending) and what it says.

    ``key`` is the canonical keyword of a known statement, ``None`` for an
    unknown statement, blank line or comment.  ``value`` is the typed value
    (``None`` when it has errors or the line is not a known statement).
    """

    __slots__ = ("raw", "lineno", "kind", "keyword", "key", "text", "value", "problems")

    def __init__(self, raw: str, lineno: int):
        self.raw = raw
        self.lineno = lineno
        self.kind = BLANK
        self.keyword = None  # as written
        self.key = None  # canonical
        self.text = ""  # value text
        self.value = None
        self.problems = ()

    def __repr__(self):
        return f"Line({self.lineno}, {self.raw!r})"

    # -- layout ---------------------------------------------------------
    def split_layout(self):
        """``(indent, keyword, sep, value, trail, comment, eol)`` of the logical line."""
        content, eol = _content_eol(self.raw)
        body, comment = _split_comment(content)
        stripped = body.lstrip(_WS)
        indent = body[: len(body) - len(stripped)]
        kw = re.match(r"\S*", stripped).group()
        rest = stripped[len(kw):]
        value = rest.lstrip(_WS)
        sep = rest[: len(rest) - len(value)]
        v2 = value.rstrip(_WS)
        trail = value[len(v2):]
        return indent, kw, sep, v2, trail, comment, eol

    @property
    def eol(self) -> str:
        return _content_eol(self.raw)[1]

    @property
    def value_col(self) -> int:
        indent, kw, sep, *_ = self.split_layout()
        return len(indent) + len(kw) + len(sep) + 1


def _content_eol(raw: str):
    """Logical content (continuations joined with a space) and the final line ending."""
    if raw.endswith("\r\n"):
        content, eol = raw[:-2], "\r\n"
    elif raw.endswith(("\n", "\r")):
        content, eol = raw[:-1], raw[-1]
    else:
        content, eol = raw, ""
    if "\\" in content and ("\n" in content or "\r" in content):
        content = re.sub(r"\\(?:\r\n|\r|\n)", " ", content)
    return content, eol


def _split_comment(content: str):
    """Split off an inline comment: a ``#`` at the start or after a blank."""
    h = content.find("#")
    while h > 0 and content[h - 1] not in _WS:
        h = content.find("#", h + 1)
    if h < 0:
        return content, ""
    # keep the blanks before the '#' with the comment
    body = content[:h].rstrip(_WS)
    return body, content[len(body):]


def _physical_lines(text: str) -> list[str]:
    if "\r" not in text:
        parts = text.split("\n")
        last = parts.pop()
        out = [p + "\n" for p in parts]
        if last:
            out.append(last)
        return out
    return _PHYS.findall(text)


def _classify(line: Line, content: str):
    """Fill ``line``'s keyword / key / text / value / problems from its logical content."""
    if "#" in content:
        content, _ = _split_comment(content)
    parts = content.split(None, 1)
    if not parts:
        line.kind = COMMENT if line.raw.lstrip(_WS).startswith("#") else BLANK
        return
    line.kind = STATEMENT
    kw = parts[0]
    line.keyword = kw
    row = st.BY_SPELLING.get(kw.lower())
    if row is None:
        line.text = parts[1].rstrip(_WS) if len(parts) > 1 else ""
        return
    line.key = row.keyword
    if row.form == st.NAME:
        text = content.lstrip(_WS)[len(kw):].strip(_WS)
    else:
        text = parts[1].rstrip() if len(parts) > 1 else ""
    line.text = text
    line.value, problems = vl.PARSERS[row.form](text, row)
    if problems:
        line.problems = tuple(problems)


class Document:
    """A parsed MTL file.  ``write()`` gives back the exact bytes."""

    def __init__(self, lines: list[Line], *, bom: str = "", eol: str = "\n", binary_at=None):
        self.lines = lines
        self.bom = bom
        self.eol = eol
        self.binary_at = binary_at  # (line, col) of the first NUL byte, or None
        self._materials = None
        self._statements = None  # id(newmtl line) -> its statement lines

    # -- reading ----------------------------------------------------------
    def write(self) -> bytes:
        return self.text().encode("utf-8", "surrogateescape")

    def text(self) -> str:
        return self.bom + "".join(ln.raw for ln in self.lines)

    @property
    def materials(self) -> list["Material"]:
        if self._materials is None:
            self._materials, self._statements = _build_materials(self)
        return self._materials

    def _statements_of(self, head: Line) -> list[Line]:
        if self._statements is None:
            self._materials, self._statements = _build_materials(self)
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

    @property
    def diagnostics(self) -> list[dg.Diagnostic]:
        """Everything the file says about itself (no file-system access)."""
        from .check import check_document

        return check_document(self)

    # -- structural edits -----------------------------------------------
    def _changed(self):
        n = 1
        for ln in self.lines:
            ln.lineno = n
            n += ln.raw.count("\n") + ln.raw.count("\r") - ln.raw.count("\r\n")
        self._materials = None
        self._statements = None

    def _ends_with_eol(self) -> bool:
        return not self.lines or self.lines[-1].raw.endswith(_EOLS)

    def _fix_final_eol(self, had_final_eol: bool):
        """After an edit, keep the file's 'no newline at end of file' style."""
        if self.lines:
            last = self.lines[-1]
            if had_final_eol and not last.raw.endswith(_EOLS):
                last.raw += self.eol
            elif not had_final_eol and last.raw.endswith(_EOLS):
                last.raw = last.raw[: len(last.raw) - len(last.eol)]
                if not last.raw:
                    self.lines.pop()
                    self._fix_final_eol(had_final_eol)

    def _insert_lines(self, index: int, new: list[Line]):
        """Insert ``new`` (each ending with an eol) before ``lines[index]``."""
        had = self._ends_with_eol()
        if index > 0 and not self.lines[index - 1].raw.endswith(_EOLS):
            self.lines[index - 1].raw += self.eol
        self.lines[index:index] = new
        self._fix_final_eol(had)
        self._changed()

    def add_material(self, name: str) -> "Material":
        """Append ``newmtl name`` at the end of the file, after a blank line."""
        _check_name(name)
        new = [_make_line(f"newmtl {name}{self.eol}", 0)]
        if self.lines and self.lines[-1].kind != BLANK:
            new.insert(0, _make_line(self.eol, 0))
        self._insert_lines(len(self.lines), new)
        return self.materials[-1]

    def _block(self, mat: "Material") -> tuple[int, int]:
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
        start, end = self._block(mat)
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
        start, end = self._block(mat)
        copies = [_make_line(ln.raw, 0) for ln in self.lines[start:end]]
        if not copies[-1].raw.endswith(_EOLS):
            copies[-1].raw += self.eol
        self._insert_lines(end, copies)
        new = next(m for m in self.materials if m.head is copies[0])
        new.rename(new_name)
        return new


def _check_name(name: str):
    if not name or name != name.strip(_WS) or "\n" in name or "\r" in name:
        raise EditError(f"invalid material name {name!r}: it must be non-empty, one line, without "
                        "leading or trailing blanks")


def _make_line(raw: str, lineno: int) -> Line:
    line = Line(raw, lineno)
    content, _ = _content_eol(raw)
    _classify(line, content)
    return line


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
    def _find(self, key: str) -> Line | None:
        row = _row(key)
        found = None
        for ln in self.lines:
            if ln.key == row.keyword:
                found = ln
        return found

    def get(self, key: str, default=None):
        ln = self._find(key)
        return default if ln is None or ln.value is None else ln.value

    def __getitem__(self, key: str):
        ln = self._find(key)
        if ln is None or ln.value is None:
            raise KeyError(key)
        return ln.value

    def __contains__(self, key: str) -> bool:
        return self._find(key) is not None

    def keys(self) -> list[str]:
        """Canonical keys of the known statements present, in file order, once each."""
        seen = []
        for ln in self.lines:
            if ln.key and ln.key not in seen:
                seen.append(ln.key)
        return seen

    def value_or_default(self, key: str):
        row = _row(key)
        v = self.get(key)
        if v is None:
            return row.default
        return v

    def unknown_statements(self) -> list[Line]:
        return [ln for ln in self.lines if ln.key is None and ln.kind == STATEMENT]

    @property
    def opacity(self) -> float:
        """Effective opacity: ``d``, else ``1 - Tr`` (``Tr 1`` on illum 0-2 is opaque)."""
        from .semantics import effective_opacity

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

    def set_text(self, key: str, text: str) -> Line:
        """Set a statement from value text; refused (``EditError``) if the text has errors.

        An existing statement keeps its spelling and layout; a new one is
        inserted after the material's last statement.
        """
        row = _row(key)
        value, problems = vl.parse_value(row, text)
        errors = [p for p in problems if dg.CODES[p[0]][0] == dg.ERROR]
        if errors:
            raise EditError(errors[0][1])
        if value is not None:  # canonical text: shortest numbers, options in order
            text = vl.render_value(row, value)
        ln = self._find(key)
        if ln is not None:
            self._rerender(ln, text)
            return ln
        return self._insert(row, text)

    def rename(self, new_name: str) -> None:
        _check_name(new_name)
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

    def _rerender(self, ln: Line, text: str):
        indent, kw, sep, _old, trail, comment, eol = ln.split_layout()
        if not sep:
            sep = " "
        new = _make_line(indent + kw + sep + text + trail + comment + eol, 0)
        # keep the node's identity so views stay valid
        for slot in Line.__slots__:
            if slot != "lineno":
                setattr(ln, slot, getattr(new, slot))
        self.doc._changed()

    def _insert(self, row: st.Statement, text: str) -> Line:
        """Insert a new statement after the material's last statement (before
        trailing blank lines and comments), indented like its first statement."""
        doc = self.doc
        anchor = self.lines[-1] if self.lines else self.head
        indent = self.lines[0].split_layout()[0] if self.lines else ""
        new = _make_line(f"{indent}{row.keyword} {text}{doc.eol}", 0)
        doc._insert_lines(doc.lines.index(anchor) + 1, [new])
        return new


def _row(key: str) -> st.Statement:
    row = st.lookup(key)
    if row is None:
        raise EditError(f"unknown statement '{key}'")
    return row


def display_text(s: str) -> str:
    """Text for humans and JSON: bytes that are not UTF-8 are read as Latin-1."""
    return "".join(chr(ord(c) - 0xDC00) if "\udc80" <= c <= "\udcff" else c for c in s) \
        if any("\udc80" <= c <= "\udcff" for c in s) else s


def _build_materials(doc: Document):
    mats: list[Material] = []
    by_head: dict[int, list[Line]] = {}
    cur = None
    for ln in doc.lines:
        if ln.kind != STATEMENT:
            continue
        if ln.key == "newmtl":
            mats.append(Material(doc, ln))
            cur = by_head[id(ln)] = []
        elif cur is not None:
            cur.append(ln)
    return mats, by_head


def parse(data: bytes | str) -> Document:
    """Parse MTL bytes (or text) into a lossless ``Document``.  Never raises."""
    if isinstance(data, (bytes, bytearray, memoryview)):
        text = bytes(data).decode("utf-8", "surrogateescape")
    else:
        text = data
    bom = ""
    if text.startswith("\ufeff"):
        bom, text = "\ufeff", text[1:]
    phys = _physical_lines(text)
    crlf = text.count("\r\n")
    lf = text.count("\n") - crlf
    cr = text.count("\r") - crlf
    eol = max((lf, "\n"), (crlf, "\r\n"), (cr, "\r"))[1] if (lf or crlf or cr) else "\n"

    binary_at = None
    nul = text.find("\0")
    if nul >= 0:
        # a binary file: keep the bytes, read nothing
        lines = []
        offset = 0
        for n, raw in enumerate(phys, 1):
            if binary_at is None and offset + len(raw) > nul:
                binary_at = (n, nul - offset + 1)
            offset += len(raw)
            ln = Line(raw, n)
            ln.kind = COMMENT
            lines.append(ln)
        return Document(lines, bom=bom, eol=eol, binary_at=binary_at)

    lines: list[Line] = []
    append = lines.append
    n = len(phys)
    i = 0
    lineno = 1
    classify = _classify
    while i < n:
        raw = phys[i]
        # content without the line ending
        if raw.endswith("\n"):
            content = raw[:-2] if raw.endswith("\r\n") else raw[:-1]
        elif raw.endswith("\r"):
            content = raw[:-1]
        else:
            content = raw
        first = lineno
        i += 1
        lineno += 1
        if content.endswith("\\") and not content.lstrip(_WS).startswith("#"):
            pieces = [content[:-1]]
            while i < n:
                nxt = phys[i]
                raw += nxt
                c2 = nxt.rstrip("\r\n")
                i += 1
                lineno += 1
                if c2.endswith("\\"):
                    pieces.append(c2[:-1])
                    continue
                pieces.append(c2)
                break
            content = " ".join(pieces)
        line = Line(raw, first)
        classify(line, content)
        append(line)
    return Document(lines, bom=bom, eol=eol)
