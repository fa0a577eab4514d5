"""The JSON view of a document (``mtlstudio dump``).

Keys use the spec's spelling (``Kd``, ``Ns``, ``map_Kd``; ``bump`` for
``map_Bump``); ``d`` is the *effective* opacity whenever ``d`` or ``Tr`` is
present (see ``semantics.py``); texture options are named without the dash,
with the missing v / w of ``-s -o -t`` filled by their defaults.
"""

from __future__ import annotations

import json
import re

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import STATEMENT, Document, Material, display_text
from mtlstudio.mtl.semantics import effective_opacity
from mtlstudio.mtl.values import Opacity


def material_to_json(mat: Material) -> dict:
    """One material: a key per statement present (the last line of a repeated one decides, as for
    look-ups), its maps, its unknown statements."""
    return _block_to_json(mat.doc, mat.head, mat.lines)


def _block_to_json(doc: Document, head, lines) -> dict:
    name = head.info[4]
    out: dict = {"name": display_text(name if name is not None else ""), "line": head.lineno}
    maps: dict = {}
    last: dict = {}  # key -> its last line's value, in order of first appearance (one pass)
    unknown_lines = []
    for ln in lines:
        info = ln.info  # (kind, keyword, key, text, value, problems): read once, not through properties
        if info[2] is not None:
            last[info[2]] = info[4]
        elif info[0] is STATEMENT:
            unknown_lines.append(ln)
    by_keyword = st.BY_KEYWORD
    for key, v in last.items():
        if v is None:
            continue
        form = by_keyword[key].form
        if form is st.COLOR:
            out[key] = v.to_json()
        elif form is st.SCALAR or form is st.INT or form is st.FLAG:
            out[key] = v
        elif form is st.NAME:
            continue
        elif form is st.MAP:
            j = v.to_json()
            j["path"] = display_text(j["path"])
            maps[key] = j
        elif key == "d":
            out["d"] = effective_opacity(Material(doc, head))[0]
            if v.halo:
                out["d_halo"] = True
        else:  # (an opacity statement other than d: its factor)
            out[key] = v.factor if isinstance(v, Opacity) else v
    if "d" not in out and last.get("Tr") is not None:
        out["d"] = effective_opacity(Material(doc, head))[0]
    out["maps"] = maps
    unknown = [{"keyword": display_text(ln.keyword), "line": ln.lineno, "text": display_text(ln.text)}
               for ln in unknown_lines]
    if unknown:
        out["unknown"] = unknown
    return out


def document_to_json(doc: Document, diagnostics) -> dict:
    return {
        "materials": [_block_to_json(doc, head, lines) for head, lines in doc.blocks()],
        "diagnostics": [d.to_json() for d in diagnostics],
    }


#: a number as orjson writes it differently from Python's json (which is what the output is):
#: orjson writes 1e-05 as 0.00001 and 1e-07 as 1e-7; on a line of its own or after a key
_ODD_NUMBER = re.compile(rb"^( *(?:\"[A-Za-z_]+\": )?)(-?(?:0\.0000\d*|\d(?:\.\d+)?e-\d+))(,?)$", re.M)
_SMALL_EXPONENT = re.compile(rb"e-\d")  # (a literal prefix: re scans for it quickly)


def to_bytes(obj) -> bytes:
    """The JSON of ``dump`` as UTF-8 (surrogate escapes kept): ``json.dumps(obj, indent=2,
    ensure_ascii=False)`` exactly, made by orjson (far quicker than json's pure-Python indenting
    encoder: docs/benchmarks.md, design measurements) where it is installed and gives the same
    text, else by json."""
    def slow():
        return json.dumps(obj, indent=2, ensure_ascii=False).encode("utf-8", "surrogateescape")

    try:
        import orjson
    except ImportError:
        return slow()
    try:
        data = orjson.dumps(obj, option=orjson.OPT_INDENT_2)
    except TypeError:  # text that is not UTF-8 (surrogates), or a value orjson does not write
        return slow()
    if b"null" in data:  # orjson writes NaN and infinities as null, json as NaN / Infinity
        return slow()
    if b"0.0000" in data or _SMALL_EXPONENT.search(data):
        data = _ODD_NUMBER.sub(lambda m: m.group(1) + repr(float(m.group(2))).encode() + m.group(3), data)
    return data


def to_text(obj) -> str:
    """``to_bytes`` as text."""
    return to_bytes(obj).decode("utf-8", "surrogateescape")
