"""Scene description drafted as plain Python data and handed to usd-core in one piece.

Authoring spec by spec through usd-core's Python bindings costs about 15 µs an attribute (a
Python -> C++ call to make the spec, another to convert and set its value); a material network has
dozens, an OBJ's groups and materials hundreds of GeomSubsets.  The exporter instead builds its
prims here (``Draft.prim``, ``Prim.attr``, ``Prim.rel``: the same names, types and values it would
give ``Sdf``), and ``Draft.commit`` writes them as usda text that ``Sdf.Layer.ImportFromString``
parses in C++ (about 1.5 µs a spec), then sets the large arrays (points, normals, st...) through
the API, straight from numpy, since parsing numbers from text is slower than that.

What reaches the layer is the same scene description as authoring it spec by spec would give
(``tests/test_usd_draft.py`` compares the two on every kind of value, hostile strings included):
numbers are written as ``repr`` of the float64 they are (a float32 value round-trips exactly),
strings and asset paths escaped as the usda grammar reads them; a value that text cannot carry
exactly is set through the API after the import instead.
"""

from __future__ import annotations

import re

#: the usda type names the exporter uses (``Sdf.ValueTypeNames`` spelled as in the text)
TOKEN, STRING, ASSET, INT, FLOAT, BOOL = "token", "string", "asset", "int", "float", "bool"
FLOAT2, FLOAT3, FLOAT4, COLOR3F, NORMAL3F = "float2", "float3", "float4", "color3f", "normal3f"
INT_ARRAY, FLOAT3_ARRAY, POINT3F_ARRAY = "int[]", "float3[]", "point3f[]"
NORMAL3F_ARRAY, TEXCOORD2F_ARRAY = "normal3f[]", "texCoord2f[]"



class T:
    """The type names by their ``Sdf.ValueTypeNames`` names (what the exporter's code reads)."""
    Token, String, Asset, Int, Float, Bool = TOKEN, STRING, ASSET, INT, FLOAT, BOOL
    Float2, Float3, Float4, Color3f, Normal3f = FLOAT2, FLOAT3, FLOAT4, COLOR3F, NORMAL3F
    IntArray, Float3Array, Point3fArray = INT_ARRAY, FLOAT3_ARRAY, POINT3F_ARRAY
    Normal3fArray, TexCoord2fArray = NORMAL3F_ARRAY, TEXCOORD2F_ARRAY


_VECTORS = {FLOAT2, FLOAT3, FLOAT4, COLOR3F, NORMAL3F}
#: arrays set through the API after the import (from numpy): name -> Vt array type
_BULK = {FLOAT3_ARRAY: "Vec3fArray", POINT3F_ARRAY: "Vec3fArray", NORMAL3F_ARRAY: "Vec3fArray",
         TEXCOORD2F_ARRAY: "Vec2fArray", INT_ARRAY: "IntArray"}
#: an int array up to this long is written in the text (a GeomSubset's indices), longer ones are set
INLINE_INTS = 64
_PLAIN = re.compile(r'[^"\\\x00-\x1f\x7f]*\Z')
_INT32 = (-(2 ** 31), 2 ** 31 - 1)


def quote(text: str) -> str:
    """A usda string literal that reads back as ``text``."""
    if _PLAIN.match(text):
        return '"' + text + '"'
    out = []
    for ch in text:
        if ch == "\\" or ch == '"':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\r":
            out.append("\\r")
        elif ch == "\t":
            out.append("\\t")
        elif ch < " " or ch == "\x7f":
            out.append("\\x%02x" % ord(ch))
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def number(x) -> str:
    """A float as text that parses back to the same float64 (so to the same float32 too)."""
    return repr(float(x))


def _asset(value) -> str | None:
    path = getattr(value, "path", value)
    if not isinstance(path, str) or any(c < " " or c == "\x7f" for c in path) or "@@@" in path:
        return None  # (set through the API)
    return "@@@" + path + "@@@" if "@" in path else "@" + path + "@"


def _value(type_name: str, value) -> str | None:
    """The text of an attribute value, or None when it is set through the API instead."""
    if type_name in (TOKEN, STRING):
        return quote(value)
    if type_name == ASSET:
        return _asset(value)
    if type_name == FLOAT:
        return number(value)
    if type_name == INT:
        return str(int(value))
    if type_name == BOOL:
        return "true" if value else "false"
    if type_name in _VECTORS:
        return "(" + ", ".join(number(c) for c in value) + ")"
    if type_name == INT_ARRAY and hasattr(value, "tolist") and len(value) <= INLINE_INTS:
        return "[" + ", ".join(map(str, value.tolist())) + "]"
    return None


def _dictionary(d: dict, indent: str) -> list[str]:
    """The lines of a dictionary value (``customData``): each entry typed as the Python binding
    would type it (bool, int / int64, double, string, string[], float3, dictionary)."""
    lines = []
    inner = indent + "    "
    for key, v in d.items():
        k = quote(str(key))
        if isinstance(v, dict):
            lines += [f"{inner}dictionary {k} = {{", *_dictionary(v, inner), f"{inner}}}"]
        elif isinstance(v, bool):
            lines.append(f"{inner}bool {k} = {'1' if v else '0'}")
        elif isinstance(v, int):
            kind = "int" if _INT32[0] <= v <= _INT32[1] else "int64"
            lines.append(f"{inner}{kind} {k} = {v}")
        elif isinstance(v, float):
            lines.append(f"{inner}double {k} = {number(v)}")
        elif isinstance(v, str):
            lines.append(f"{inner}string {k} = {quote(v)}")
        elif type(v).__name__ == "StringArray":
            lines.append(f"{inner}string[] {k} = [{', '.join(quote(x) for x in v)}]")
        elif type(v).__name__ == "Vec3f":
            lines.append(f"{inner}float3 {k} = ({', '.join(number(c) for c in v)})")
        else:
            raise TypeError(f"customData {key!r}: no scene-description type for {type(v).__name__}")
    return lines


class Attr:
    __slots__ = ("prim", "name", "type_name", "uniform", "default", "connections", "info", "path")

    def __init__(self, prim: Prim, name: str, type_name: str, default, uniform: bool):
        self.prim, self.name, self.type_name, self.uniform = prim, name, type_name, uniform
        self.default, self.connections, self.info = default, [], {}
        self.path = f"{prim.path}.{name}"


class Rel:
    __slots__ = ("name", "targets")

    def __init__(self, name: str, targets: list):
        self.name, self.targets = name, targets


class Prim:
    """A ``def`` prim: its properties in the order they were made, its metadata, its children."""

    __slots__ = ("name", "type_name", "path", "children", "properties", "info", "api_schemas")

    def __init__(self, parent: Prim | None, name: str, type_name: str):
        self.name, self.type_name = name, type_name
        self.path = f"{parent.path}/{name}" if parent is not None else f"/{name}"
        self.children: list[Prim] = []
        self.properties: dict = {}
        self.info: dict = {}  # metadata: kind, displayName, customData
        self.api_schemas: list[str] = []  # prepended
        if parent is not None:
            parent.children.append(self)

    def attr(self, name: str, type_name: str, default=None, *, uniform: bool = False) -> Attr:
        a = self.properties[name] = Attr(self, name, type_name, default, uniform)
        return a

    def apply(self, schema: str) -> None:
        """Prepend an API schema (``MaterialBindingAPI``) to the prim's ``apiSchemas``, once."""
        if schema not in self.api_schemas:
            self.api_schemas.append(schema)

    def rel(self, name: str, target: str) -> Rel:
        r = self.properties[name] = Rel(name, [target])
        return r

    @property
    def attributes(self) -> dict:
        return {k: p for k, p in self.properties.items() if isinstance(p, Attr)}


class Draft:
    """A layer being drafted: its metadata and root prims."""

    def __init__(self):
        self.metadata: dict = {}  # upAxis, metersPerUnit, defaultPrim
        self.roots: list[Prim] = []

    def prim(self, parent: Prim | None, name: str, type_name: str) -> Prim:
        p = Prim(parent, name, type_name)
        if parent is None:
            self.roots.append(p)
        return p

    def text(self) -> tuple[str, list]:
        """``(usda text, [the attributes whose values are set after the import]``)."""
        out = ["#usda 1.0", "("]
        for key, v in self.metadata.items():
            out.append(f"    {key} = {quote(v) if isinstance(v, str) else number(v)}")
        out.append(")")
        later: list = []
        for p in self.roots:
            self._prim(p, "", out, later)
        return "\n".join(out) + "\n", later

    def _prim(self, p: Prim, indent: str, out: list, later: list) -> None:
        head = f'{indent}def {p.type_name} "{p.name}"' if p.type_name else f'{indent}def "{p.name}"'
        meta = []
        inner = indent + "    "
        if p.api_schemas:
            meta.append(f"{inner}prepend apiSchemas = [{', '.join(quote(s) for s in p.api_schemas)}]")
        for key, v in p.info.items():
            if key == "customData":
                meta += [f"{inner}customData = {{", *_dictionary(v, inner), f"{inner}}}"]
            else:
                meta.append(f"{inner}{key} = {quote(v)}")
        out += [head + " (", *meta, f"{indent})"] if meta else [head]
        out.append(indent + "{")
        for prop in p.properties.values():
            if isinstance(prop, Rel):
                out.append(f"{inner}rel {prop.name} = [{', '.join('<' + t + '>' for t in prop.targets)}]")
                continue
            decl = f"{inner}{'uniform ' if prop.uniform else ''}{prop.type_name} {prop.name}"
            text = None if prop.default is None else _value(prop.type_name, prop.default)
            if prop.default is not None and text is None:
                later.append(prop)
            line = decl if text is None else f"{decl} = {text}"
            if prop.info:
                line += " (\n" + "\n".join(f"{inner}    {k} = {quote(v)}" for k, v in prop.info.items()) \
                    + f"\n{inner})"
            out.append(line)
            if prop.connections:
                out.append(f"{decl}.connect = [{', '.join('<' + c + '>' for c in prop.connections)}]")
        for child in p.children:
            self._prim(child, inner, out, later)
        out.append(indent + "}")

    def commit(self, layer) -> None:
        """Make ``layer`` (an Sdf layer, replaced whole) hold what was drafted."""
        from pxr import Sdf, Vt

        text, later = self.text()
        if not layer.ImportFromString(text):
            raise ValueError("usd-core could not read the drafted layer")
        with Sdf.ChangeBlock():
            for a in later:
                value = a.default
                bulk = _BULK.get(a.type_name)
                if bulk is not None and hasattr(value, "dtype"):
                    value = getattr(Vt, bulk).FromNumpy(value)
                elif a.type_name == ASSET:
                    value = Sdf.AssetPath(getattr(value, "path", value))
                layer.GetAttributeAtPath(a.path).default = value

    def layer(self, ext: str = ".usda"):
        """An anonymous Sdf layer holding what was drafted."""
        from pxr import Sdf

        layer = Sdf.Layer.CreateAnonymous(ext)
        self.commit(layer)
        return layer
