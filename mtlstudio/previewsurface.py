"""UsdPreviewSurface's schema, as plain data: every input's type, default, texturability, colour
space and the order the exporter writes and the importer reads it.  The preview's reader
(``usd/surface_network.py``), the preview itself (``preview/surface.py``), the exporter and the
importer (``usd/mapping.py``) all read this one table.  Nothing here imports the rest of the package."""

from __future__ import annotations

from typing import NamedTuple


class SurfaceInput(NamedTuple):
    """One input of UsdPreviewSurface (the specification, openusd.org "UsdPreviewSurface
    Specification"): its type and default; whether a texture may feed it, reading ``rgb`` (a colour)
    or one channel; whether ``sourceColorSpace = auto`` reads its texture as sRGB; whether the
    preview draws it; and where the exporter authors it and the importer reads it back (their
    order: the layer's and the MTL's)."""

    name: str
    type: str  # color3f | float | int | normal3f
    default: object
    texturable: bool = True
    colour: bool = False
    srgb: bool = False
    previewed: bool = True
    export_at: int | None = None
    import_at: int | None = None


#: UsdPreviewSurface's inputs, in the specification's order: the one schema the preview's reader, the
#: exporter (``usd/mapping.py``) and the importer read
SCHEMA: tuple[SurfaceInput, ...] = (
    SurfaceInput("diffuseColor", "color3f", (0.18, 0.18, 0.18), colour=True, srgb=True, export_at=0, import_at=0),
    SurfaceInput("emissiveColor", "color3f", (0.0, 0.0, 0.0), colour=True, srgb=True, export_at=1, import_at=2),
    SurfaceInput("useSpecularWorkflow", "int", 0, texturable=False),
    SurfaceInput("specularColor", "color3f", (0.0, 0.0, 0.0), colour=True, srgb=True, export_at=2, import_at=1),
    SurfaceInput("metallic", "float", 0.0, export_at=3, import_at=3),
    SurfaceInput("roughness", "float", 0.5, export_at=4, import_at=8),
    SurfaceInput("clearcoat", "float", 0.0, export_at=7, import_at=6),
    SurfaceInput("clearcoatRoughness", "float", 0.01, export_at=8, import_at=7),
    SurfaceInput("opacity", "float", 1.0, export_at=5, import_at=4),
    SurfaceInput("opacityThreshold", "float", 0.0, texturable=False),
    SurfaceInput("ior", "float", 1.5, texturable=False, export_at=6, import_at=5),
    SurfaceInput("normal", "normal3f", (0.0, 0.0, 1.0), colour=True, export_at=10, import_at=9),
    SurfaceInput("displacement", "float", 0.0, previewed=False, export_at=9, import_at=10),
    SurfaceInput("occlusion", "float", 1.0),
)
BY_NAME = {i.name: i for i in SCHEMA}
#: the inputs the preview reads, with the specification's defaults
DEFAULTS = {i.name: i.default for i in SCHEMA if i.previewed}
#: the inputs that may be textured: colour inputs read rgb, the others one channel
TEXTURED = tuple(i.name for i in SCHEMA if i.texturable and i.previewed)
COLOUR_INPUTS = tuple(i.name for i in SCHEMA if i.colour)
#: the order the exporter authors the inputs in (the layer's), and the importer reads them (the MTL's)
EXPORT_ORDER = tuple(i.name for i in sorted((i for i in SCHEMA if i.export_at is not None), key=lambda i: i.export_at))
IMPORT_ORDER = tuple(i.name for i in sorted((i for i in SCHEMA if i.import_at is not None), key=lambda i: i.import_at))
