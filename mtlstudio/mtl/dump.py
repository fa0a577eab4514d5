"""The JSON view of a document (``mtlstudio dump``).

Keys use the spec's spelling (``Kd``, ``Ns``, ``map_Kd``; ``bump`` for
``map_Bump``); ``d`` is the *effective* opacity whenever ``d`` or ``Tr`` is
present (see ``semantics.py``); texture options are named without the dash,
with the missing v / w of ``-s -o -t`` filled by their defaults.
"""

from __future__ import annotations

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import Document, Material, display_text
from mtlstudio.mtl.semantics import effective_opacity
from mtlstudio.mtl.values import Color, Opacity, TextureMap


def _json_value(v):
    if isinstance(v, (Color, TextureMap)):
        return v.to_json()
    if isinstance(v, Opacity):
        return v.factor
    if isinstance(v, str):
        return display_text(v)
    return v


def material_to_json(mat: Material) -> dict:
    out: dict = {"name": mat.display_name, "line": mat.line}
    maps: dict = {}
    for key in mat.keys():
        row = st.BY_KEYWORD[key]
        if row.form == st.NAME:
            continue
        v = mat.get(key)
        if v is None:
            continue
        if row.form == st.MAP:
            j = v.to_json()
            j["path"] = display_text(j["path"])
            maps[key] = j
        elif key == "d":
            out["d"] = effective_opacity(mat)[0]
            if v.halo:
                out["d_halo"] = True
        else:
            out[key] = _json_value(v)
    if "d" not in out and mat.get("Tr") is not None:
        out["d"] = effective_opacity(mat)[0]
    out["maps"] = maps
    unknown = [{"keyword": display_text(ln.keyword), "line": ln.lineno, "text": display_text(ln.text)}
               for ln in mat.unknown_statements()]
    if unknown:
        out["unknown"] = unknown
    return out


def document_to_json(doc: Document, diagnostics) -> dict:
    return {
        "materials": [material_to_json(m) for m in doc.materials],
        "diagnostics": [d.to_json() for d in diagnostics],
    }
