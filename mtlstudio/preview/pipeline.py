"""The one path from a material to an image: every caller (``render``, thumbnails, the editor, the
accuracy report) prepares its material and scene here, so each gets the same clamping and warnings.

* ``prepare_material``: a ``Material`` view (or a hand-built ``PreviewMaterial``) as the preview
  reads it, with what a renderer cannot use clamped, and a warning for each change;
* ``prepare_scene``: lights and ambient light sanitised the same way;
* ``render_material``: both, then one render through the GPU (or the float64 reference).
"""

from __future__ import annotations

import os
from dataclasses import replace

from mtlstudio.preview.material import PreviewMaterial, preview_material, sanitize_material
from mtlstudio.preview.scene import Scene, sanitize_light

_GPU = None


def shared_gpu_renderer():
    """One GL renderer per process (one context, one program cache)."""
    global _GPU
    if _GPU is None:
        from mtlstudio.preview.gpu import GLRenderer

        _GPU = GLRenderer()
    return _GPU


def prepare_material(material, convention: str = "auto") -> tuple[PreviewMaterial, list[str]]:
    """``(PreviewMaterial, warnings)`` for a ``Material`` view or a ``PreviewMaterial``
    (``convention``: how its maps are meant, see ``mtl.semantics.convention``)."""
    pm = material if isinstance(material, PreviewMaterial) else preview_material(material, convention)
    pm, notes = sanitize_material(pm)
    return pm, list(pm.notes) + notes


def prepare_scene(scene: Scene) -> tuple[Scene, list[str]]:
    """``(Scene, warnings)``: every light sanitised, negative ambient light clamped to 0."""
    warnings = []
    lights = []
    for lt in scene.lights:
        lt2, notes = sanitize_light(lt)
        lights.append(lt2)
        warnings += notes
    if min(scene.ambient) < 0:
        warnings.append("negative ambient light clamped to 0")
    env = scene.environment
    if env is not None:
        warnings += [f"environment {env.name}: {n}" for n in env.notes]
    return replace(scene, lights=tuple(lights), ambient=tuple(max(0.0, a) for a in scene.ambient)), warnings


def render_material(material, folder: str, mesh, scene: Scene, settings, *, reference: bool = False,
                    renderer=None, allow_outside: bool = False, convention: str = "auto"):
    """Render a ``Material`` view (or a ``PreviewMaterial``).  ``folder`` is where its textures are
    looked up (and only there, unless ``allow_outside``).  Negative or non-finite values are clamped
    here, with a warning for each.

    Returns ``(image, warnings)``: a float (size, size, 4) premultiplied linear image, row 0 at the top.
    """
    if settings.model == USD_MODEL:
        raise ValueError("the UsdPreviewSurface preview of an MTL material goes through the USD export: "
                         "usd.look.render_surface_of")
    pm, warnings = prepare_material(material, convention)
    scene, notes = prepare_scene(scene)
    renderer, loader = _renderer_and_loader(folder, settings, reference, renderer, allow_outside)
    image = renderer.render(pm, scene, mesh, settings, loader)
    return image, warnings + notes + renderer.warnings


def _renderer_and_loader(folder, settings, reference, renderer, allow_outside):
    """The renderer (the float64 reference, or the shared GPU one unless given) and a texture
    loader of ``folder`` reading textures reduced to what a frame of this size can show (a
    12000 x 12000 map is not needed whole, and JPEGs decode straight at the smaller size)."""
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.preview.textures import TextureLoader

    if renderer is None:
        if reference:
            from mtlstudio.preview.reference import ReferenceRenderer

            renderer = ReferenceRenderer()
        else:
            renderer = shared_gpu_renderer()
    # textures read at what the picture can use: 8 texels a pixel along a side (a texture tiled or
    # zoomed on the mesh keeps detail), at least 1024: a 16384^2 EXR for a 64-px render is read
    # reduced to 1024^2 as it is decoded, not kept at 4096^2 (G3)
    loader = TextureLoader(FileResolver(os.path.abspath(folder), allow_outside=allow_outside),
                           max_size=max(1024, 8 * settings.size))
    return renderer, loader


#: the ``Settings.model`` of the UsdPreviewSurface preview (``preview/surface.py``)
USD_MODEL = "usdpreviewsurface"


def render_surface(surf, folder: str, mesh, scene: Scene, settings, *, reference: bool = False, renderer=None,
                   allow_outside: bool = True):
    """Render a ``surface.SurfaceInputs`` (its texture paths are absolute: ``folder`` is where the
    loader looks, ``allow_outside`` whether it may look elsewhere); ``(image, warnings)``."""
    from mtlstudio.preview.surface import sanitize_surface

    surf, clamped = sanitize_surface(surf)
    scene, warnings = prepare_scene(scene)
    renderer, loader = _renderer_and_loader(folder, settings, reference, renderer, allow_outside)
    image = renderer.render(surf, scene, mesh, settings, loader)
    return image, list(surf.notes) + clamped + warnings + renderer.warnings
