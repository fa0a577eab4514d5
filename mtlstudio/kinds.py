"""What kind of file a path names: one registry for every command, the API and the editor.

``kind_of(path)`` answers ``"mtl"``, ``"obj"``, ``"usd"`` or ``"image"`` from the file's suffix;
where the suffix says nothing (none, or one no kind claims) it looks at the first bytes of a regular
file (the crate's ``PXR-USDC``, ``#usda``, a usdz's zip, image signatures, the first statement of a
text file).  A command names the kinds it takes (``ACCEPTS``) and refuses the others with one clear
line (``refusal``)::

    x.png: error: thumbs takes .mtl, .obj and USD files, not an image
"""

from __future__ import annotations

import os
import stat
from typing import NamedTuple

MTL, OBJ, USD, IMAGE = "mtl", "obj", "usd", "image"


class Kind(NamedTuple):
    name: str
    label: str  # "a USD file": how a message names one
    plural: str  # ".mtl", "USD": how a message names the kind in a list
    suffixes: tuple[str, ...]


KINDS: tuple[Kind, ...] = (
    Kind(MTL, "an MTL library", ".mtl", (".mtl",)),
    Kind(OBJ, "an OBJ model", ".obj", (".obj",)),
    Kind(USD, "a USD file", "USD", (".usd", ".usda", ".usdc", ".usdz")),
    Kind(IMAGE, "an image", "image", (".png", ".jpg", ".jpeg", ".exr", ".tif", ".tiff", ".hdr", ".tga", ".bmp",
                                             ".dds")),
)
BY_NAME = {k.name: k for k in KINDS}
_BY_SUFFIX = {s: k.name for k in KINDS for s in k.suffixes}

#: the kinds each command takes as an input; a folder given to a batch is searched for ``FOLDER_KINDS``
ACCEPTS: dict[str, tuple[str, ...]] = {
    "check": (MTL, OBJ, USD),
    "dump": (MTL,),
    "render": (MTL, USD),
    "thumbs": (MTL, OBJ, USD),
    "convert": (MTL, OBJ, USD),
    "edit": (MTL, OBJ),
}
FOLDER_KINDS: tuple[str, ...] = (MTL, OBJ)
#: what ``thumbs`` finds in a folder: USD assets too
THUMBS_FOLDER_KINDS: tuple[str, ...] = (MTL, OBJ, USD)

_SNIFF_BYTES = 4096
_SIGNATURES = ((b"PXR-USDC", USD), (b"#usda", USD), (b"\x89PNG\r\n\x1a\n", IMAGE), (b"\xff\xd8\xff", IMAGE),
               (b"v/1\x01", IMAGE), (b"II*\x00", IMAGE), (b"MM\x00*", IMAGE), (b"#?RADIANCE", IMAGE),
               (b"#?RGBE", IMAGE), (b"BM", IMAGE))
_OBJ_WORDS = {b"v", b"vt", b"vn", b"vp", b"f", b"l", b"p", b"o", b"g", b"s", b"usemtl", b"mtllib"}


def suffix_kind(path: str) -> str | None:
    """The kind the suffix names (any letter case), or None."""
    return _BY_SUFFIX.get(os.path.splitext(os.fspath(path))[1].lower())


def is_package(path: str) -> bool:
    """Whether a USD file is a usdz package (a zip of layers and textures) rather than one layer."""
    return os.fspath(path).lower().endswith(".usdz")


def kind_of(path: str, default: str | None = None) -> str | None:
    """The kind of the file at ``path``: by its suffix, else by its first bytes (only a regular
    file is looked into, never a FIFO or device); ``default`` when neither tells."""
    kind = suffix_kind(path)
    if kind is not None:
        return kind
    return sniff(_head(path)) or default


def _head(path: str) -> bytes:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError:
        return b""
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return b""
        return os.read(fd, _SNIFF_BYTES)
    except OSError:
        return b""
    finally:
        os.close(fd)


def sniff(head: bytes) -> str | None:
    """The kind the first bytes of a file show, or None."""
    for magic, kind in _SIGNATURES:
        if head.startswith(magic):
            return kind
    if head.startswith(b"PK\x03\x04") and len(head) >= 30:  # a zip: a usdz when its first member is a layer
        n = int.from_bytes(head[26:28], "little")
        if head[30:30 + n].lower().endswith((b".usd", b".usda", b".usdc")):
            return USD
        return None
    if b"\0" in head:
        return None
    for line in head.splitlines():
        words = line.split(None, 1)
        if not words or words[0].startswith(b"#"):
            continue
        word = words[0].lower()
        if word == b"newmtl":
            return MTL
        if word in _OBJ_WORDS:
            return OBJ
    return None


def listing(kinds) -> str:
    """``.mtl, .obj and USD files``."""
    names = [BY_NAME[k].plural for k in kinds]
    text = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    return text + " files"


def refusal(command: str, kind: str | None) -> str:
    """Why ``command`` does not take a file of ``kind``: ``render takes .mtl and USD files, not an
    OBJ model``."""
    what = BY_NAME[kind].label if kind in BY_NAME else "a file of a kind it does not know"
    return f"{command} takes {listing(ACCEPTS[command])}, not {what}"


def accepted(command: str, path: str) -> tuple[str | None, str | None]:
    """``(kind, None)`` for a file ``command`` takes (an unknown kind is read as the command's
    first kind, whose reader says what is wrong with it), or ``(kind, why not)``."""
    takes = ACCEPTS[command]
    kind = kind_of(path, default=takes[0])
    if kind in takes:
        return kind, None
    return kind, refusal(command, kind)
