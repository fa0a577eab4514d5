"""The Blinn-Phong / Phong preview renderer.

* ``scene``: plain data for lights, camera, settings;
* ``material``: what the preview reads of an MTL material;
* ``features``: the feature set (shader variant) a scene calls for;
* ``programs``: the GLSL of ``mtlstudio/shaders``, compiled per feature set;
* ``gpu``: the moderngl renderer (EGL headless, or any GL 3.3 context);
* ``reference`` and ``lighting64``: the float64 numpy twin;
* ``pipeline``: the one path from a material to an image (``render_material``).

This module only gathers the names a caller needs; modules of the package import the modules.
"""

from __future__ import annotations

from mtlstudio.preview.material import PreviewMaterial, preview_material, sanitize_material
from mtlstudio.preview.pipeline import prepare_material, prepare_scene, render_material, shared_gpu_renderer
from mtlstudio.preview.scene import (DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Light, Scene, Settings, parse_light,
                                    sanitize_light)

__all__ = ["Camera", "DEFAULT_AMBIENT", "DEFAULT_LIGHTS", "Light", "PreviewMaterial", "Scene", "Settings",
           "parse_light", "prepare_material", "prepare_scene", "preview_material", "render_material",
           "sanitize_light", "sanitize_material", "shared_gpu_renderer"]
