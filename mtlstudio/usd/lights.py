"""A USD file's own lights (UsdLux) as the preview's: a ``DomeLight`` is the environment, the other
lights the nearest light the preview has.

Each light's radiance is ``color x intensity x 2^exposure`` (UsdLux), divided by its area when
``normalize`` is on; the preview's light colour is what a white Lambertian surface facing it at
distance d reflects, times d^2 (``preview/scene.py``), so:

* ``DistantLight``: a directional light toward the light's +Z axis, colour = radiance;
* ``SphereLight`` (radius r): a point light with attenuation 1/d^2, colour = radiance x r^2;
* ``DiskLight`` (radius r) and ``RectLight`` (width x height, area A): a spot light along the
  light's -Z axis, cone 0..90 degrees (a smooth stand-in for the cosine of an area light), colour
  = radiance x A / pi, attenuation 1/d^2;
* ``DomeLight``: its ``inputs:texture:file`` (a lat-long .hdr / .exr, OpenEXR's orientation) times
  the colour, at intensity x 2^exposure, turned as its transform turns it about +Y; without a
  texture, that colour from every direction.

Other lights (cylinder, geometry, portal, plugin lights) are left out with a note.  Only lights
that are visible, defined and not of a proxy or guide purpose count; time is the default time.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from mtlstudio.mtl.document import display_text
from mtlstudio.preview.scene import DIRECTIONAL, MAX_LIGHTS_PER_TYPE, POINT, SPOT, Light


@dataclass
class StageLights:
    lights: list = field(default_factory=list)  # preview/scene.Light
    dome: object = None  # preview/environment.Environment
    notes: list = field(default_factory=list)

    @property
    def any(self) -> bool:
        return bool(self.lights) or self.dome is not None


def _get(attr, default):
    v = attr.Get() if attr else None
    return default if v is None else v


def _colour_and_scale(light) -> tuple:
    """``(color, intensity x 2^exposure)`` of a UsdLux light."""
    rgb = tuple(float(c) for c in _get(light.GetColorAttr(), (1.0, 1.0, 1.0)))
    return rgb, float(_get(light.GetIntensityAttr(), 1.0)) * 2.0 ** float(_get(light.GetExposureAttr(), 0.0))


def _radiance(light) -> tuple:
    """color x intensity x 2^exposure, per channel."""
    rgb, scale = _colour_and_scale(light)
    return tuple(c * scale for c in rgb)


def _yaw(matrix) -> float:
    """The turn about +Y of a transform's rotation, in degrees (its +Z axis projected on XZ)."""
    z = matrix.TransformDir((0.0, 0.0, 1.0))
    return math.degrees(math.atan2(z[0], z[2])) if abs(z[0]) + abs(z[2]) > 1e-12 else 0.0


def _dome(prim, light, matrix, anchor, allow_outside, scratch, notes):
    from mtlstudio.preview.environment import Environment, read_environment, uniform_environment
    from mtlstudio.usd.importer import unpacked

    from pxr import UsdLux

    rgb, scale = _colour_and_scale(light)
    dome = UsdLux.DomeLight(prim)
    asset = _get(dome.GetTextureFileAttr(), None)
    fmt = str(_get(dome.GetTextureFormatAttr(), "automatic"))
    name = display_text(prim.GetPath().pathString)
    path = (asset.resolvedPath or "") if asset is not None and asset.path else ""
    if asset is not None and asset.path and not path:
        notes.append(f"DomeLight {name}: texture '{display_text(asset.path)}' not found; its colour is used")
    if path and fmt not in ("automatic", "latlong"):
        notes.append(f"DomeLight {name}: texture format {fmt} is not read (latlong only); its colour is used")
        path = ""
    if path and ".usdz[" not in path:
        real = os.path.realpath(path)
        if not allow_outside and not real.startswith(anchor + os.sep):
            notes.append(f"DomeLight {name}: texture '{display_text(asset.path)}' leaves the file's folder; it is "
                         "not read (use --allow-outside to read it); its colour is used")
            path = ""
    env = None
    if path:
        try:
            env = read_environment(unpacked(path, scratch))
            notes += [f"DomeLight {name}: {n}" for n in env.notes]
        except (OSError, ValueError) as e:
            notes.append(f"DomeLight {name}: texture '{display_text(asset.path)}': {e}; its colour is used")
    if env is None:
        base = uniform_environment(rgb, name=name)
    else:
        base = Environment(np.ascontiguousarray(env.pixels * np.asarray(rgb, np.float32)), env.name)
    return base.placed(_yaw(matrix), scale)


def _nearest(kind, prim, light, matrix):
    """A DistantLight, SphereLight, RectLight or DiskLight as a preview light."""
    from pxr import UsdLux

    rgb = _radiance(light)
    origin = tuple(float(c) for c in matrix.Transform((0.0, 0.0, 0.0)))
    forward = tuple(float(c) for c in matrix.TransformDir((0.0, 0.0, -1.0)))
    normalize = bool(_get(light.GetNormalizeAttr(), False))
    if kind == "DistantLight":
        return Light(DIRECTIONAL, tuple(-c for c in forward), rgb)
    if kind == "SphereLight":
        r = float(_get(UsdLux.SphereLight(prim).GetRadiusAttr(), 0.5))
        area = 4.0 * math.pi * r * r
        k = r * r / (area if normalize and area > 0 else 1.0)
        return Light(POINT, origin, tuple(c * k for c in rgb), attenuation=(0.0, 0.0, 1.0))
    if kind == "DiskLight":
        r = float(_get(UsdLux.DiskLight(prim).GetRadiusAttr(), 0.5))
        area = math.pi * r * r
    else:
        rect = UsdLux.RectLight(prim)
        area = float(_get(rect.GetWidthAttr(), 1.0)) * float(_get(rect.GetHeightAttr(), 1.0))
    k = (1.0 if normalize else area) / math.pi
    return Light(SPOT, origin, tuple(c * k for c in rgb), attenuation=(0.0, 0.0, 1.0), spot_dir=forward,
                 inner_deg=0.0, outer_deg=90.0)


NEAREST = ("DistantLight", "SphereLight", "RectLight", "DiskLight")


def stage_lights(path: str, *, allow_outside: bool = False, scratch: str | None = None, stage=None) -> StageLights:
    """The lights of a USD file (check its composition first: ``usd.composition.check_composition``),
    or of its ``stage`` when it is open already."""
    from pxr import Usd, UsdGeom, UsdLux

    stage = stage or Usd.Stage.Open(path)
    anchor = os.path.realpath(os.path.dirname(os.path.abspath(path)))
    out = StageLights()
    cache = UsdGeom.XformCache(Usd.TimeCode.Default())
    for prim in stage.Traverse():
        if not prim.HasAPI(UsdLux.LightAPI) and not prim.IsA(UsdLux.BoundableLightBase) and \
                not prim.IsA(UsdLux.NonboundableLightBase):
            continue
        img = UsdGeom.Imageable(prim)
        if img and (img.ComputeVisibility() == UsdGeom.Tokens.invisible or
                    img.ComputePurpose() in (UsdGeom.Tokens.proxy, UsdGeom.Tokens.guide)):
            continue
        kind = prim.GetTypeName()
        light = UsdLux.LightAPI(prim)
        matrix = cache.GetLocalToWorldTransform(prim)
        name = display_text(prim.GetPath().pathString)
        if kind in ("DomeLight", "DomeLight_1"):
            if out.dome is not None:
                out.notes.append(f"DomeLight {name}: a second dome light; the first one is used")
                continue
            out.dome = _dome(prim, light, matrix, anchor, allow_outside, scratch or os.path.dirname(path), out.notes)
        elif kind in NEAREST:
            lt = _nearest(kind, prim, light, matrix)
            if sum(1 for x in out.lights if x.type == lt.type) >= MAX_LIGHTS_PER_TYPE:
                out.notes.append(f"{kind} {name}: more than {MAX_LIGHTS_PER_TYPE} {lt.type} lights; left out")
                continue
            out.lights.append(lt)
        else:
            out.notes.append(f"{kind or 'light'} {name}: not a light the preview has; left out")
    return out
