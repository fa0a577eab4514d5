"""The editor's recent files: ``$XDG_CONFIG_HOME/mtlstudio/recent.json`` (``~/.config`` by
default), the last ten libraries and OBJ files opened or saved, newest first."""

from __future__ import annotations

import json
import os

RECENT_MAX = 10


def recent_file() -> str:
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return os.path.join(base, "mtlstudio", "recent.json")


def load() -> list[str]:
    """The recent files that still exist (an unreadable or odd list is no list; a FIFO or device
    planted there is not waited on, a file over 1 MB not read)."""
    from mtlstudio.mtl.resolver import read_input

    try:
        if os.path.getsize(recent_file()) > 2 ** 20:
            return []
        items = json.loads(read_input(recent_file()).decode("utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(items, list):
        return []
    return [p for p in items if isinstance(p, str) and os.path.isfile(p)][:RECENT_MAX]


def add(path: str) -> None:
    """Put ``path`` first (written atomically; a config folder that cannot be written is no error)."""
    from mtlstudio.fileio import write_atomic

    path = os.path.abspath(path)
    items = [path] + [p for p in load() if p != path]
    try:
        os.makedirs(os.path.dirname(recent_file()), exist_ok=True)
        write_atomic(recent_file(), json.dumps(items[:RECENT_MAX], indent=1).encode("utf-8"))
    except OSError:
        pass
