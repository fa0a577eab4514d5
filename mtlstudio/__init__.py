"""mtlstudio: a material authoring tool for Wavefront MTL files."""

from mtlstudio.mtl.document import Document, EditError, Line, Material, parse
from mtlstudio.mtl.values import Color, Opacity, TextureMap
from mtlstudio.version import VERSION

__all__ = ["Color", "Document", "EditError", "Line", "Material", "Opacity", "TextureMap", "parse"]
__version__ = VERSION
