"""What a USD file pulls in, checked before usd-core opens it: every sublayer, reference and
payload a regular file inside the input's folder (unless allowed)."""

from __future__ import annotations

import os

from mtlstudio.kinds import is_package
from mtlstudio.mtl.document import display_text


class CompositionError(OSError):
    """A USD file that pulls in a layer from outside its folder (or a FIFO, a device...)."""


def check_composition(usd_path: str, *, allow_outside: bool = False) -> None:
    """Open the layer and, one by one, every layer it pulls in (sublayers, references, payloads),
    each only after it is found to be a regular file inside the input's folder (unless
    ``allow_outside``): nothing outside is composed, copied or even read, and a FIFO cannot hang
    the read.  Raises ``CompositionError`` naming the first layer that is not."""
    import stat

    from pxr import Sdf

    root = os.path.realpath(os.path.dirname(os.path.abspath(usd_path)))
    todo, seen = [os.path.abspath(usd_path)], set()
    while todo:
        path = todo.pop()
        real = os.path.realpath(path)
        if real in seen:
            continue
        seen.add(real)
        if not allow_outside and not (real == root or real.startswith(root + os.sep)):
            raise CompositionError(f"{display_text(usd_path)}: it pulls in {display_text(path)}, outside its folder; "
                                   "not read (--allow-outside reads it)")
        try:
            regular = stat.S_ISREG(os.stat(real).st_mode)
        except OSError:
            continue  # a layer that does not exist: USD reports it (and composes without it)
        if not regular:
            raise CompositionError(f"{display_text(usd_path)}: it pulls in {display_text(path)}, which is not a "
                                   "regular file; not read")
        layer = Sdf.Layer.FindOrOpen(real)
        if layer is None or is_package(real):
            continue  # (a package's own layers lie inside it)
        for ref in layer.GetExternalReferences():
            if ref and "://" not in ref:
                todo.append(ref if os.path.isabs(ref) else os.path.join(os.path.dirname(real), ref))
