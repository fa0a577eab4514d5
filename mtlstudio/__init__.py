"""mtlstudio: a material authoring tool for Wavefront MTL files.

The Python API (``docs/api.md``)::

    import mtlstudio
    lib = mtlstudio.load("samples/studio.mtl")      # a Library: .materials, lib["name"] -> Material
    lib["glossy_plastic"].set("Ns", 250)            # changes only that line
    lib.save("out.mtl")                             # atomic; lib.save() writes back in place
    diags = mtlstudio.check("samples/studio.mtl")   # [Diagnostic(path, line, col, severity, code, message)]
    img = mtlstudio.render("samples/studio.mtl", "glossy_plastic", size=256)   # float32 (256, 256, 4)
    usd = mtlstudio.to_usd(["samples/studio_scene.obj"], "out", format="usdz")  # written paths
    mtl = mtlstudio.from_usd(usd[0], "back")        # written MTL paths
    pngs = mtlstudio.thumbnails(["samples/studio.mtl"], "thumbs", size=128, sheet=True)

Functions
---------
load, check, render, to_usd, from_usd, thumbnails
    What ``mtlstudio check / render / convert / thumbs`` do; keyword arguments mirror the flags.
parse
    MTL bytes (or text) to a lossless ``Document``; never opens a file.

Classes
-------
Library, Document, Material, Line
    A library read from a file; the document model and its typed views.
Diagnostic
    One finding: ``path``, ``line``, ``col``, ``severity``, ``code``, ``message``.
Color, Opacity, TextureMap
    Statement values.
RenderOptions, ThumbnailOptions, ConvertOptions
    The options of render / thumbnails / to_usd (the commands' flags), checked once; ``options=``.
MtlstudioError, OptionError, BatchError, MtlstudioWarning, EditError
    What goes wrong, and what is worth knowing.
"""

from mtlstudio.api import (BatchError, Library, MtlstudioError, MtlstudioWarning, check, from_usd, load, render,
                           thumbnails, to_usd)
from mtlstudio.options import ConvertOptions, OptionError, RenderOptions, ThumbnailOptions
from mtlstudio.mtl.diagnostics import Diagnostic
from mtlstudio.mtl.document import Document, EditError, Line, Material, parse
from mtlstudio.mtl.values import Color, Opacity, TextureMap
from mtlstudio.version import VERSION

__all__ = ["BatchError", "Color", "ConvertOptions", "Diagnostic", "Document", "EditError", "Library", "Line",
           "Material", "MtlstudioError", "MtlstudioWarning", "Opacity", "OptionError", "RenderOptions", "TextureMap",
           "ThumbnailOptions", "check", "from_usd", "load", "parse", "render", "thumbnails", "to_usd"]
__version__ = VERSION
