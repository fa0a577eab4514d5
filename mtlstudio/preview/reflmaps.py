"""An MTL material's ``refl`` maps as an environment: a sphere map or six cube faces resampled
into one lat-long image (``environment.Environment``), which is then prefiltered and looked up
like any environment (``sharpness`` picks the blur).

* ``-type sphere``: OpenGL's sphere map, the reflection seen from the front: the direction
  ``R`` is at ``(s, t) = (R.x / m + 1/2, R.y / m + 1/2)``, ``m = 2 sqrt(R.x^2 + R.y^2 + (R.z + 1)^2)``
  (the centre reflects the camera's side, +Z; the rim what lies behind the object), fixed in the world;
* ``-type cube_front|cube_back|cube_left|cube_right|cube_top|cube_bottom``: each face the picture
  seen from the centre of the cube looking at that face, image up being +Y (front is -Z, the way
  the default camera looks; right is +X; top and bottom are seen with the head tilted back or
  forward from facing the front).  A face that is missing reads black.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.images import srgb_to_linear
from mtlstudio.preview.environment import Environment, bilinear, clean_radiance, directions

WIDTH = 512

#: face -> (the axis it looks along, sign, the direction of its image's +s, of its image's +t)
CUBE_FACES = {
    "cube_front": (2, -1.0, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "cube_back": (2, 1.0, (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "cube_right": (0, 1.0, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "cube_left": (0, -1.0, (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "cube_top": (1, 1.0, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "cube_bottom": (1, -1.0, (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
}


def _linear(image) -> np.ndarray:
    px = np.asarray(image.pixels[..., :3], np.float64)
    if image.is_float:
        return px
    return srgb_to_linear(px / 255.0 if image.pixels.dtype == np.uint8 else px)


def sphere_to_latlong(px: np.ndarray, width: int = WIDTH) -> np.ndarray:
    d = directions(width, width // 2)
    m = 2.0 * np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2 + (d[..., 2] + 1.0) ** 2)
    m = np.maximum(m, 1e-9)
    return bilinear(px, np.stack([d[..., 0] / m + 0.5, d[..., 1] / m + 0.5], axis=-1), wrap_u=False)


def cube_to_latlong(faces: dict, width: int = WIDTH) -> np.ndarray:
    """Faces (name -> linear (h, w, 3), any may be missing) to a lat-long image."""
    d = directions(width, width // 2)
    major = np.argmax(np.abs(d), axis=-1)
    out = np.zeros(d.shape)
    for name, (axis, sign, s_dir, t_dir) in CUBE_FACES.items():
        px = faces.get(name)
        sel = (major == axis) & (np.sign(d[..., axis]) == sign)
        if px is None or not sel.any():
            continue
        v = d[sel]
        depth = np.abs(v[:, axis])
        s = (v @ np.asarray(s_dir)) / depth * 0.5 + 0.5
        t = (v @ np.asarray(t_dir)) / depth * 0.5 + 0.5
        out[sel] = bilinear(px, np.stack([s, t], axis=-1), wrap_u=False)
    return out


def refl_environment(slots, loader) -> tuple[Environment | None, list[str]]:
    """``(Environment, warnings)`` of a material's ``refl`` slots (``material.refl_slots``); None
    when no map could be read (the scene's environment is reflected instead)."""
    warnings = []
    images = {}
    for kind, slot in slots:
        image, warning = loader.load(slot) if loader is not None else (None, "no texture loader")
        if warning:
            warnings.append(warning.replace("; using a fallback", ""))
        if image is not None and not image.fallback:
            images[kind] = _linear(image)
    if not images:
        return None, warnings
    if "sphere" in images:
        px = sphere_to_latlong(images["sphere"])
    else:
        missing = [k for k in CUBE_FACES if k not in images]
        if missing:
            warnings.append(f"refl: no {', '.join(missing)} face; {'it reads' if len(missing) == 1 else 'they read'}"
                            " black")
        px = cube_to_latlong(images)
    px, notes = clean_radiance(px.astype(np.float32))
    name = "refl " + " ".join(f"{k}:{s.path}" for k, s in slots)
    return Environment(px, name, notes=tuple(notes)), warnings


def sharpness_roughness(sharpness: float) -> float:
    """The blur ``sharpness`` asks for, as the roughness whose prefiltered level is looked up:
    1 - log10(1 + sharpness) / 3, so 1000 (the sharpest) is a mirror, the default 60 a soft
    reflection (0.40) and 0 the widest blur."""
    s = min(max(float(sharpness), 0.0), 1000.0)
    return min(max(1.0 - math.log10(1.0 + s) / 3.0, 0.0), 1.0)


def reflection_of(mat, loader, cache: dict) -> tuple[Environment | None, list[str]]:
    """The environment of a material's refl maps (None without any), made once per set of maps
    and folder (``cache``: a dict the caller keeps, at most 16 entries)."""
    if not mat.refl:
        return None, []
    root = getattr(getattr(loader, "resolver", None), "root", None)
    key = (root, tuple((kind, slot.path) for kind, slot in mat.refl))
    hit = cache.get(key)
    if hit is None:
        hit = refl_environment(mat.refl, loader)
        while len(cache) >= 16:
            cache.pop(next(iter(cache)))
        cache[key] = hit
    return hit
