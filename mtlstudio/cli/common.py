"""What every command shares: the usage error and the one-line message for an unreadable file."""

from __future__ import annotations

from mtlstudio.mtl.document import display_text


class UsageError(Exception):
    """A command line that cannot be run: exit 2 with the usage."""


def read_error(path: str, e: OSError) -> str:
    return f"{display_text(path)}:1:1: error: cannot read the file: {e.strerror or e} [io-error]"
