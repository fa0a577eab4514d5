"""The Blinn-Phong / Phong preview renderer.

* ``scene``: plain data for lights, camera, settings;
* ``material``: what the preview reads of an MTL material;
* ``features``: the feature set (shader variant) a scene calls for;
* ``gpu``: the moderngl renderer (EGL headless, or any GL 3.3 context);
* ``reference``: the float64 numpy twin;
* ``render_material``: one call from an MTL file to an image.
"""

from __future__ import annotations

import os

from mtlstudio.render.material import PreviewMaterial, preview_material, sanitize_material
from mtlstudio.render.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Light, Scene, Settings, parse_light, sanitize_light

__all__ = ["Camera", "DEFAULT_AMBIENT", "DEFAULT_LIGHTS", "Light", "PreviewMaterial", "Scene", "Settings",
           "parse_light", "preview_material", "render_material", "sanitize_light"]

_GPU = None


def shared_gpu_renderer():
    """One GL renderer per process (one context, one program cache)."""
    global _GPU
    if _GPU is None:
        from mtlstudio.render.gpu import GLRenderer

        _GPU = GLRenderer()
    return _GPU


def render_material(material, folder: str, mesh, scene: Scene, settings: Settings, *, reference: bool = False,
                    renderer=None):
    """Render a ``Material`` view (or a ``PreviewMaterial``).  ``folder`` is where its textures are
    looked up.  Negative or non-finite values are clamped here, with a warning for each.

    Returns ``(image, warnings)``: a float (size, size, 4) premultiplied linear image, row 0 at the top.
    """
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.render.textures import TextureLoader

    pm = material if isinstance(material, PreviewMaterial) else preview_material(material)
    pm, notes = sanitize_material(pm)
    warnings = list(pm.notes) + notes
    lights = []
    for lt in scene.lights:
        lt2, notes = sanitize_light(lt)
        lights.append(lt2)
        warnings += notes
    if min(scene.ambient) < 0:
        warnings.append("negative ambient light clamped to 0")
    scene = Scene(tuple(lights), tuple(max(0.0, a) for a in scene.ambient), scene.camera)
    if renderer is None:
        if reference:
            from mtlstudio.render.reference import ReferenceRenderer

            renderer = ReferenceRenderer()
        else:
            renderer = shared_gpu_renderer()
    loader = TextureLoader(FileResolver(os.path.abspath(folder)))
    image = renderer.render(pm, scene, mesh, settings, loader)
    warnings += renderer.warnings
    return image, warnings
