"""The editor's remembered lists, in ``$XDG_CONFIG_HOME/mtlstudio/`` (``~/.config`` by default):
``recent.json``, the last ten libraries and OBJ files opened or saved, newest first (and
``outside.json``, ``outside.py``'s)."""

from __future__ import annotations

import json
import os

RECENT_MAX = 10


def config_file(name: str = "recent.json") -> str:
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return os.path.join(base, "mtlstudio", name)


def recent_file() -> str:
    return config_file("recent.json")


def read_list(name: str) -> list[str]:
    """A remembered list of paths (an unreadable or odd list is no list; a FIFO or device planted
    there is not waited on, a file over 1 MB not read)."""
    from mtlstudio.mtl.resolver import read_input

    try:
        if os.path.getsize(config_file(name)) > 2 ** 20:
            return []
        items = json.loads(read_input(config_file(name)).decode("utf-8"))
    except (OSError, ValueError):
        return []
    return [p for p in items if isinstance(p, str)] if isinstance(items, list) else []


def write_list(name: str, items: list[str]) -> None:
    """Written atomically; a config folder that cannot be written is no error."""
    from mtlstudio.fileio import write_atomic

    try:
        os.makedirs(os.path.dirname(config_file(name)), exist_ok=True)
        write_atomic(config_file(name), json.dumps(items, indent=1).encode("utf-8"))
    except OSError:
        pass


def load() -> list[str]:
    """The recent files that still exist."""
    return [p for p in read_list("recent.json") if os.path.isfile(p)][:RECENT_MAX]


def add(path: str) -> None:
    """Put ``path`` first."""
    path = os.path.abspath(path)
    write_list("recent.json", ([path] + [p for p in load() if p != path])[:RECENT_MAX])
