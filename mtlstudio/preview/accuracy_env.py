"""The environment knobs of ``mtlstudio bench accuracy``: what the prefiltered split sum
(``prefilter.EnvKnobs``) costs and how close it comes to the Monte-Carlo ground truth
(``environment64``: the studio environment integrated against the BRDF, importance-sampled).

The scene is the studio environment alone (no direct light, no ambient light), so that only the
environment's approximations differ.  Each knob is varied on its own from ``DEFAULT_KNOBS``:
GGX samples per texel of the prefilter, roughness levels, the radiance map's width, the irradiance
map's width (on a matte surface, where only it matters) and the DFG table's size (on a glossy
dielectric).  Frame times are the GPU's; the prefilter's own time (once per environment, cached
on disk) is said in the setting's label.
"""

from __future__ import annotations

import time
from dataclasses import replace

from mtlstudio.preview.environment import studio
from mtlstudio.preview.prefilter import DEFAULT_KNOBS, compute
from mtlstudio.preview.scene import Camera, Scene
from mtlstudio.preview.surface import SurfaceInputs
from mtlstudio.previewsurface import DEFAULTS

METAL = SurfaceInputs("metal (environment)", {**DEFAULTS, "diffuseColor": (0.95, 0.64, 0.54), "metallic": 1.0,
                                              "roughness": 0.35})
MATTE = SurfaceInputs("matte (environment)", {**DEFAULTS, "diffuseColor": (0.8, 0.8, 0.8), "roughness": 1.0,
                                              "useSpecularWorkflow": 1, "specularColor": (0.0, 0.0, 0.0)})
GLOSSY = SurfaceInputs("glossy (environment)", {**DEFAULTS, "diffuseColor": (0.2, 0.3, 0.6), "roughness": 0.25,
                                                "clearcoat": 1.0, "clearcoatRoughness": 0.05})
#: knob -> (the EnvKnobs field, its settings, the material it is measured on)
KNOBS = {
    "env samples": ("samples", (8, 16, 32, 64, 128), METAL),
    "env levels": ("levels", (3, 4, 5, 6, 7), METAL),
    "env map size": ("size", (64, 128, 256, 512), METAL),
    "env irradiance": ("irradiance", (8, 16, 32, 64), MATTE),
    "env lut": ("lut", (8, 16, 32, 64), GLOSSY),
}
#: Monte-Carlo samples per pixel and lobe of the ground truth
TRUTH_SAMPLES = 1024


def environment_knobs(gpu, base, mesh, wanted, truths, add, log=None) -> None:
    """Add a row per setting of each wanted environment knob (``add(knob, setting, fn, gt=...)``)."""
    from mtlstudio.preview.reference import ReferenceRenderer

    env = studio()
    scene = Scene((), (0.0, 0.0, 0.0), Camera(), environment=env)
    usd = replace(base, model="usdpreviewsurface", msaa=1)
    ref = ReferenceRenderer()
    ref.env_samples = TRUTH_SAMPLES
    for knob, (field, settings, surf) in KNOBS.items():
        if knob not in wanted:
            continue
        key = f"truth {surf.name}"
        if key not in truths:
            t = time.perf_counter()
            truths[key] = ref.render(surf, scene, mesh, usd)
            if log:
                log(f"(the Monte-Carlo truth of {surf.name}: {time.perf_counter() - t:.1f} s)")
        truths[knob] = truths[key]
        for value in settings:
            knobs = replace(DEFAULT_KNOBS, **{field: value})
            t = time.perf_counter()
            compute(env, knobs)
            cost = time.perf_counter() - t
            label = f"{value}" + (" (default)" if getattr(DEFAULT_KNOBS, field) == value else "")
            if field != "lut":
                label += f" (prefilter {cost:.2f} s)"
            add(knob, label, lambda k=knobs, s=surf: gpu.render(s, scene, mesh, replace(usd, env_knobs=k)),
                gt=truths[key])
