"""The lines of an MTL file: each logical line a ``Line`` that holds its exact raw text and what it
says, and the fast readers that split a text into them.

``\\``-continued physical lines are one logical line; every line ending (LF, CRLF, CR, mixed,
none at the end) is kept in the raw text.  ``document.py`` builds the ``Document`` from these.
"""

from __future__ import annotations

import contextlib
import gc
import re

from mtlstudio.mtl import statements as st
from mtlstudio.mtl import values as vl

BLANK, COMMENT, STATEMENT = "blank", "comment", "statement"

_PHYS = re.compile(r"[^\r\n]*(?:\r\n|[\r\n])|[^\r\n]+")
#: the blanks that separate words of a line
WS = " \t\v\f"
#: what a line ending ends with
EOLS = ("\n", "\r")
BLANK_INFO = (BLANK, None, None, "", None, ())
COMMENT_INFO = (COMMENT, None, None, "", None, ())


class Line:
    """One logical line: its raw text (with line ending) and what it says.

    ``key`` is the canonical keyword of a known statement, ``None`` for an
    unknown statement, blank line or comment.  ``value`` is the typed value
    (``None`` when it has errors or the line is not a known statement).
    """

    __slots__ = ("raw", "lineno", "info")

    def __init__(self, raw: str, lineno: int, info: tuple = None):
        self.raw = raw
        self.lineno = lineno
        # (kind, keyword as written, canonical key, value text or None, value, problems);
        # one tuple, shared by identical lines
        self.info = info or BLANK_INFO

    kind = property(lambda self: self.info[0], doc="blank, comment or statement")
    keyword = property(lambda self: self.info[1], doc="the keyword as written")
    key = property(lambda self: self.info[2], doc="the canonical keyword of a known statement, else None")
    value = property(lambda self: self.info[4], doc="the typed value, None when it has errors")
    problems = property(lambda self: self.info[5], doc="(code, message, offset) findings of the value parser")

    @property
    def text(self) -> str:
        """The value text: everything after the keyword, less comment and trailing blanks."""
        t = self.info[3]
        return self.split_layout()[3] if t is None else t

    def __repr__(self):
        return f"Line({self.lineno}, {self.raw!r})"

    # -- layout ---------------------------------------------------------
    def split_layout(self):
        """``(indent, keyword, sep, value, trail, comment, eol)`` of the logical line."""
        content, eol = content_eol(self.raw)
        body, comment = split_comment(content)
        stripped = body.lstrip(WS)
        indent = body[: len(body) - len(stripped)]
        kw = re.match(r"\S*", stripped).group()
        rest = stripped[len(kw):]
        value = rest.lstrip(WS)
        sep = rest[: len(rest) - len(value)]
        v2 = value.rstrip(WS)
        trail = value[len(v2):]
        return indent, kw, sep, v2, trail, comment, eol

    @property
    def eol(self) -> str:
        return content_eol(self.raw)[1]

    @property
    def value_col(self) -> int:
        indent, kw, sep, *_ = self.split_layout()
        return len(indent) + len(kw) + len(sep) + 1


def content_eol(raw: str):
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


def split_comment(content: str):
    """Split off an inline comment: a ``#`` at the start or after a blank."""
    h = content.find("#")
    while h > 0 and content[h - 1] not in WS:
        h = content.find("#", h + 1)
    if h < 0:
        return content, ""
    # keep the blanks before the '#' with the comment
    body = content[:h].rstrip(WS)
    return body, content[len(body):]


def argument(rest: str) -> str:
    """The argument of a name statement (``usemtl``, ``mtllib``, ``o``, ``g``, ``s`` of an OBJ):
    the rest of the line without an inline comment (a ``#`` at the start or after a blank, as in
    MTL), stripped; ``usemtl Red # base`` names ``Red``, ``usemtl Red#1`` names ``Red#1``."""
    return split_comment(rest)[0].strip(WS) if "#" in rest else rest


def physical_lines(text: str) -> list[str]:
    if "\r" not in text:
        parts = text.split("\n")
        last = parts.pop()
        out = [p + "\n" for p in parts]
        if last:
            out.append(last)
        return out
    return _PHYS.findall(text)


_ROW_BY_CASE: dict[str, st.Statement | None] = {}  # keyword as written -> row (memo of BY_SPELLING)
_MEMO_OF: list = [st.BY_SPELLING]  # the table the memo was made from


def sync_memo() -> None:
    """Forget the keyword memo when the statement table was swapped (``statements.using``)."""
    if _MEMO_OF[0] is not st.BY_SPELLING:
        _ROW_BY_CASE.clear()
        _MEMO_OF[0] = st.BY_SPELLING


def analyze(content: str) -> tuple:
    """``(kind, keyword, key, text, value, problems)`` of one logical line's content.

    The common shapes (three or one plain number for a colour, one number for
    a scalar, a small integer, a name) take a fast path that checks the same
    rules as the full parsers in ``values.py`` and falls back to them on
    anything unusual.
    """
    body = content
    if "#" in content:
        body = split_comment(content)[0]
    parts = body.split()
    if not parts:
        return COMMENT_INFO if content.lstrip(WS).startswith("#") else BLANK_INFO
    kw = parts[0]
    try:
        row = _ROW_BY_CASE[kw]
    except KeyError:
        row = _ROW_BY_CASE[kw] = st.BY_SPELLING.get(kw.lower())
    n = len(parts)
    if row is None:
        return (STATEMENT, kw, None, body.split(None, 1)[1].rstrip(WS) if n > 1 else "", None, ())
    form = row.form
    if body.isascii() and "_" not in body:
        try:
            if form is st.COLOR and (n == 4 or n == 2):
                a = float(parts[1])
                if n == 4:
                    b, c = float(parts[2]), float(parts[3])
                else:
                    b = c = a
                t = a + b + c
                if t - t == 0.0 and a >= 0.0 and b >= 0.0 and c >= 0.0:
                    return (STATEMENT, kw, row.keyword, None, vl.Color((a, b, c)), ())
            elif n == 2 and (form is st.SCALAR or form is st.OPACITY):
                a = float(parts[1])
                lo, hi = row.valid
                if a - a == 0.0 and lo <= a <= hi:
                    return (STATEMENT, kw, row.keyword, None, a if form is st.SCALAR else vl.Opacity(a), ())
            elif n == 2 and form is st.INT and parts[1].isdigit():
                a = int(parts[1])
                if a <= row.valid[1]:
                    return (STATEMENT, kw, row.keyword, None, a, ())
        except ValueError:
            pass
    if form is st.NAME:
        text = body.lstrip(WS)[len(kw):].strip(WS)
        if text:
            return (STATEMENT, kw, "newmtl", text, text, ())
    else:
        text = body.split(None, 1)[1].rstrip() if n > 1 else ""
    value, problems = vl.PARSERS[form](text, row)
    return (STATEMENT, kw, row.keyword, text, value, tuple(problems))


def make_line(raw: str, lineno: int) -> Line:
    sync_memo()
    return Line(raw, lineno, analyze(content_eol(raw)[0]))


#: the most characters of a value a message quotes (a 20 MB usemtl name is not echoed whole)
QUOTE_LIMIT = 200


def brief(text: str, limit: int = QUOTE_LIMIT) -> str:
    """``text`` as a message quotes it: whole up to ``limit`` characters, else its start, an ellipsis
    and how long it was."""
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text)} characters)"


def display_text(s: str) -> str:
    """Text for humans and JSON: bytes that are not UTF-8 are read as Latin-1."""
    if s.isascii():  # (nearly every name: no character to look at)
        return s
    return "".join(chr(ord(c) - 0xDC00) if "\udc80" <= c <= "\udcff" else c for c in s) \
        if any("\udc80" <= c <= "\udcff" for c in s) else s


@contextlib.contextmanager
def no_gc():
    """Pause the cyclic GC: parsing and indexing make about one object per line
    and no cycles, and GC passes over a large heap would cost more than the work."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def index_blocks(lines: list[Line]) -> list[tuple[Line, list[Line]]]:
    blocks = []
    cur = None
    with no_gc():
        for ln in lines:
            info = ln.info
            if info[0] is not STATEMENT:
                continue
            if info[2] == "newmtl":
                cur = []
                blocks.append((ln, cur))
            elif cur is not None:
                cur.append(ln)
    return blocks


def parse_lf(text: str) -> list[Line]:
    """Fast path: LF line endings only and no continuations."""
    sync_memo()
    contents = text.split("\n")
    last = contents.pop()
    lines: list[Line] = []
    append = lines.append
    analyze_line = analyze
    # Real files repeat lines a lot (`illum 2`, `Ka 0 0 0`, `d 1`): parse each
    # distinct content once; values are immutable, so lines can share them.
    memo: dict[str, tuple] = {}
    memo_get = memo.get
    blocks: list[tuple[Line, list[Line]]] = []  # the material index, built on the way
    cur = None
    lineno = 0
    for lineno, content in enumerate(contents, 1):
        info = memo_get(content)
        if info is None:
            info = memo[content] = analyze_line(content)
        line = Line(content + "\n", lineno, info)
        append(line)
        if info[0] is STATEMENT:
            if info[2] == "newmtl":
                cur = []
                blocks.append((line, cur))
            elif cur is not None:
                cur.append(line)
    if last:
        append(Line(last, lineno + 1, analyze_line(last)))
        blocks = None  # let the index be rebuilt with the last line
    return lines, blocks


def parse_general(phys: list[str]) -> list[Line]:
    """Any line endings, ``\\`` continuations (joined with a space)."""
    sync_memo()
    lines: list[Line] = []
    append = lines.append
    n = len(phys)
    i = 0
    lineno = 1
    memo: dict[str, tuple] = {}
    while i < n:
        raw = phys[i]
        content = content_eol(raw)[0]
        first = lineno
        i += 1
        lineno += 1
        if content.endswith("\\") and not content.lstrip(WS).startswith("#"):
            pieces = [content[:-1]]
            while i < n:
                nxt = phys[i]
                raw += nxt
                c2 = content_eol(nxt)[0]
                i += 1
                lineno += 1
                if c2.endswith("\\"):
                    pieces.append(c2[:-1])
                    continue
                pieces.append(c2)
                break
            content = " ".join(pieces)
        info = memo.get(content)
        if info is None:
            info = memo[content] = analyze(content)
        append(Line(raw, first, info))
    return lines
