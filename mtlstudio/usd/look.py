"""What the exported USD will look like: an MTL material through the USD export's own mapping,
shown by the UsdPreviewSurface preview (``preview/surface.py``, ``shaders/usdsurface.frag``).

``surface_of_material`` writes the material with ``usd.network.Author`` (the exporter itself) into
a layer in memory and reads its UsdPreviewSurface back, so ``mtlstudio render --model
usdpreviewsurface`` of an MTL material and ``mtlstudio render`` of its exported USD are the same
picture; ``usd_surfaces`` reads every UsdPreviewSurface material of any USD file."""

from __future__ import annotations

import os

from mtlstudio.mtl.document import display_text
from mtlstudio.preview.surface import SurfaceInputs
from mtlstudio.usd.surface_network import read_surface


def surface_of_material(mat, folder: str, scratch: str, *, convention: str = "auto",
                        allow_outside: bool = False, specular: str = "fitted") -> SurfaceInputs:
    """An MTL material as the USD export writes it: through ``usd.network.Author`` into a layer in
    memory (baked textures go to ``scratch``, a folder the caller removes), read back."""
    from pxr import Usd, UsdShade

    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.usd.export import Report, begin

    out = os.path.join(scratch, "preview.usda")
    report = Report()
    draft, _, scope, author = begin(out, report, FileResolver(folder, allow_outside=allow_outside), None,
                                    convention=convention, specular=specular)
    prim = author.material(scope, "Preview", mat)
    stage = Usd.Stage.Open(draft.layer())
    shader = UsdShade.Material(stage.GetPrimAtPath(prim.path)).ComputeSurfaceSource()[0]
    surf = read_surface(shader, scratch, getattr(mat, "display_name", "surface"))
    # the export's warnings name the material; the notes of one material's look do not (whoever
    # shows them names it once: no "material 'x': material 'x':")
    own = f"material '{display_text(mat.name)}': "
    notes = tuple(w[len(own):] if w.startswith(own) else w for w in report.warnings)
    return SurfaceInputs(surf.name, surf.values, surf.textures, notes)


def usd_surfaces(path: str):
    """``[(material name, SurfaceInputs)]`` of every UsdPreviewSurface material in a USD file
    (check its composition first: ``usd.composition.check_composition``)."""
    from pxr import Usd, UsdShade

    stage = Usd.Stage.Open(path)
    anchor = os.path.dirname(os.path.abspath(path))
    out = []
    from mtlstudio.usd.surface_network import material_prims

    for prim in material_prims(stage):
        shader = UsdShade.Material(prim).ComputeSurfaceSource()[0]
        if shader and shader.GetIdAttr().Get() == "UsdPreviewSurface":
            name = prim.GetCustomData().get("mtlstudio", {}).get("mtl_name") or prim.GetName()
            out.append((name, read_surface(shader, anchor, name)))
    return out


def render_surface_of(material, folder: str, mesh, scene, settings, *, reference: bool = False, renderer=None,
                      allow_outside: bool = False, convention: str = "auto", specular: str = "fitted"):
    """An MTL material under the UsdPreviewSurface preview: ``(image, warnings)`` (baked textures
    in a scratch folder, removed after)."""
    import tempfile

    from mtlstudio.preview.pipeline import render_surface

    with tempfile.TemporaryDirectory(prefix="mtlstudio-surface-") as scratch:
        surf = surface_of_material(material, os.path.abspath(folder), scratch, convention=convention,
                                   allow_outside=allow_outside, specular=specular)
        # (the exporter kept every texture inside the folder unless allowed; what it baked lies in
        # the scratch folder)
        return render_surface(surf, folder, mesh, scene, settings, reference=reference, renderer=renderer,
                              allow_outside=True)

