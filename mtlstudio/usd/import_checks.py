"""What USD -> MTL checks on the way back (``importer.py``): a texture name an MTL can hold, the
statements customData's ``unknown`` may add, and an ``illum 0`` material the export wrote unlit."""

from __future__ import annotations

from mtlstudio.mtl.document import display_text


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
