"""What USD -> MTL checks on the way back (``importer.py``): a texture name an MTL can hold, the
statements customData's ``unknown`` may add, an ``illum 0`` material the export wrote unlit, who
wrote the file (``producer``), and what an MTL cannot hold (``Unheld``)."""

from __future__ import annotations

import re

from mtlstudio.mtl.document import display_text

_BLENDER = re.compile(r"\bBlender\b")


def producer(stage, convention: str = "auto") -> str:
    """``blender`` for a layer Blender wrote (its ``doc`` or ``customLayerData`` ``creator`` says
    "Blender v5.0.1"; ``--convention blender`` says so for any file, ``spec`` for none), else ``""``."""
    if convention != "auto":
        return "blender" if convention == "blender" else ""
    layer = stage.GetRootLayer()
    said = f"{layer.documentation or ''} {layer.customLayerData.get('creator', '')}"
    return "blender" if _BLENDER.search(said) else ""


class Unheld:
    """What the MTL cannot hold, said in one line per file: ``input (materials)``, each input once."""

    def __init__(self):
        self.by_input: dict = {}

    def add(self, what: str, material: str) -> None:
        self.by_input.setdefault(what, []).append(material)

    def line(self) -> str | None:
        if not self.by_input:
            return None
        parts = []
        for what, names in self.by_input.items():
            more = f", and {len(names) - 1} more" if len(names) > 1 else ""
            parts.append(f"{what} ('{display_text(names[0])}'{more})")
        return "an MTL has no statement for " + "; ".join(parts) + ": kept as comments in the materials"


def reads_back(key: str, text: str, file: str) -> bool:
    """Whether ``key text`` in an MTL reads back as ``file`` (a file named ``tex.png -bm 5`` would
    read as ``tex.png`` with the option ``-bm 5``: MTL has no quoting)."""
    from mtlstudio.mtl.document import parse

    tm = parse(f"newmtl m\n{key} {text}\n".encode("utf-8", "surrogateescape")).materials[0].get(key)
    return tm is not None and tm.path == file


def unlit_as_written(values: dict, maps: dict, assets: dict) -> None:
    """An ``illum 0`` material, which the export wrote as emission over a black diffuseColor: the
    emission is its Kd (and map_Kd) again; its own Ke, if any, comes back from customData."""
    values.pop("Kd", None)
    if "Ke" in values:
        values["Kd"] = values.pop("Ke")
    if "map_Ke" in maps:
        maps["map_Kd"] = maps.pop("map_Ke")
        if "map_Ke" in assets:
            assets["map_Kd"] = assets.pop("map_Ke")


def unknown_lines(unknown, name, warnings) -> list:
    """customData's ``unknown`` as the statements to write back: a list of text lines, each a
    statement mtlstudio does not know (customData is anybody's text: a lone string is one line, not
    one line per character; an entry ``Kd 9 9 9`` would override the network's value, so it is
    left out with a warning)."""
    from mtlstudio.mtl.lines import make_line

    if isinstance(unknown, (str, bytes)):
        unknown = [unknown]
    try:
        items = list(unknown)
    except TypeError:
        warnings.append(f"material '{display_text(name)}': customData 'unknown' is not a list of lines; not written")
        return []
    out = []
    for line in items:
        if not isinstance(line, str):
            warnings.append(f"material '{display_text(name)}': customData 'unknown' holds {type(line).__name__} "
                            "entries, not lines: not written")
            continue
        key = make_line(line.split("\n", 1)[0] + "\n", 0).key
        if key is not None:
            warnings.append(f"material '{display_text(name)}': customData 'unknown' entry "
                            f"'{display_text(line)[:80]}' is a {key} statement: not written (the network's "
                            "value stands)")
            continue
        out.append(line)
    return out


def unheld_inputs(surface, name: str, unheld: Unheld) -> list[str]:
    """Comment lines for what a UsdPreviewSurface says that an MTL has no statement for (an
    ``opacityThreshold`` cut-out, ``occlusion``, a texture's rotation), each also counted in ``unheld``."""
    from mtlstudio.usd.surface_network import connected_texture, get

    out = []
    threshold = get(surface, "opacityThreshold")
    if isinstance(threshold, (int, float)) and threshold > 0:
        out.append(f"# opacityThreshold {threshold:.6g} (UsdPreviewSurface: opaque where opacity >= it, cut out "
                   "below; an MTL has no statement for it)")
        unheld.add("opacityThreshold", name)
    from mtlstudio.usd.surface_network import st_rotation

    for inp in surface.GetInputs():
        t, _ = connected_texture(inp)
        turn = st_rotation(t) if t is not None else 0.0
        if turn:
            out.append(f"# {inp.GetBaseName()} texture turned {turn:.6g} degrees (UsdTransform2d rotation; an MTL's "
                       "-o and -s cannot turn a texture)")
            unheld.add("UsdTransform2d rotation", name)
    tex, _ = connected_texture(surface.GetInput("occlusion"))
    asset = get(tex, "file") if tex is not None else None
    value = get(surface, "occlusion")
    if asset is not None and getattr(asset, "path", ""):
        out.append(f"# occlusion texture {asset.path} (an MTL has no statement for it)")
        unheld.add("occlusion", name)
    elif isinstance(value, (int, float)) and value != 1:
        out.append(f"# occlusion {value:.6g} (an MTL has no statement for it)")
        unheld.add("occlusion", name)
    return out


def mtl_name_of(prim):
    """The MTL name of a Material prim: the one the export kept (bytes where it was not UTF-8),
    else its ``displayName``, else its prim name."""
    from mtlstudio.usd.mapping import unkept_bytes

    kept = unkept_bytes(dict(prim.GetCustomData().get("mtlstudio", {})))
    name = kept.get("mtl_name")
    if isinstance(name, (str, bytes)):  # ('' is a name: Blender's nameless material comes back nameless)
        return name
    return prim.GetDisplayName() or prim.GetName()
