"""Plain data for a preview: lights, camera, settings.  The GPU renderer and
the float64 reference read the same objects.

Light specs (the ``--light`` syntax of ``mtlstudio render``)::

    directional:X,Y,Z[:R,G,B]                 X,Y,Z points from the surface toward the light
    point:X,Y,Z[:R,G,B[:KC,KL,KQ]]            position; attenuation 1/(kc + kl d + kq d^2), default 1,0,0
    spot:X,Y,Z:DX,DY,DZ[:R,G,B[:INNER,OUTER[:KC,KL,KQ]]]
                                              position, the direction the spot shines, cone half-angles
                                              in degrees (default 20, 30), smooth falloff between them

Any spec may end with ``:id=F`` and / or ``:is=F``, the diffuse and specular
intensities (default 1), which multiply the colour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

DIRECTIONAL, POINT, SPOT = "directional", "point", "spot"
LIGHT_TYPES = (DIRECTIONAL, POINT, SPOT)
MAX_LIGHTS_PER_TYPE = 8


class SpecError(ValueError):
    pass


@dataclass(frozen=True)
class Light:
    """One light.  ``vector`` is the direction toward the light (directional)
    or the position (point, spot); ``spot_dir`` the direction a spot shines."""

    type: str
    vector: tuple[float, float, float]
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    diffuse: float = 1.0  # Id = color * diffuse
    specular: float = 1.0  # Is = color * specular
    attenuation: tuple[float, float, float] = (1.0, 0.0, 0.0)  # kc, kl, kq
    spot_dir: tuple[float, float, float] = (0.0, 0.0, -1.0)
    inner_deg: float = 20.0
    outer_deg: float = 30.0

    @property
    def Id(self):
        return tuple(c * self.diffuse for c in self.color)

    @property
    def Is(self):
        return tuple(c * self.specular for c in self.color)

    @property
    def trivial_attenuation(self) -> bool:
        return self.type == DIRECTIONAL or tuple(self.attenuation) == (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float] = (0.0, 0.0, 3.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fov_deg: float = 45.0
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)  # (a USD asset's camera may roll)

    def view_proj(self):
        """The world -> clip matrix (float64, column vectors)."""
        from mtlstudio.preview.transforms import clip_planes, look_at, perspective

        return perspective(self.fov_deg, 1.0, *clip_planes(self.position)) @ look_at(self.position, self.target,
                                                                                     self.up)


@dataclass(frozen=True)
class Settings:
    """How to render: shading mode, specular model, MSAA samples, size."""

    size: int = 512
    shading: str = "phong"  # phong | gouraud | flat
    model: str = "blinn-phong"  # blinn-phong | phong
    msaa: int = 1
    energy_normalized: bool = False
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    filtering: str = "trilinear"  # nearest | bilinear | trilinear (mipmapped); the reference is bilinear
    precision: str = "highp"  # highp | mediump (fragment shader; honoured only where the driver does)
    env_knobs: object = None  # prefilter.EnvKnobs of the environment maps (None: the defaults)
    background: object = None  # None: transparent; (r, g, b): that linear colour; "env": the environment


@dataclass(frozen=True)
class Scene:
    """What lights a frame: direct lights, the ambient light and the environment
    (``environment.Environment``, or None); ``ambient_env``: Ia is the environment's irradiance
    (``--ambient env``) instead of ``ambient``."""

    lights: tuple[Light, ...]
    ambient: tuple[float, float, float] = (0.1, 0.1, 0.1)
    camera: Camera = field(default_factory=Camera)
    environment: object = None
    ambient_env: bool = False


#: the camera of model thumbnails (``--camera auto``): a three-quarter view from above, distance 3
#: (it frames the unit sphere)
THREE_QUARTER = tuple(3.0 * c / math.sqrt(1.6 ** 2 + 1.1 ** 2 + 2.2 ** 2) for c in (1.6, 1.1, 2.2))

#: with no --light: a key light from the upper right front, a dim fill from the
#: left, and a rim light behind; documented in docs/rendering.md
DEFAULT_LIGHTS: tuple[Light, ...] = (
    Light(DIRECTIONAL, (1.0, 1.0, 2.0), (1.0, 0.98, 0.95), diffuse=0.9, specular=1.0),
    Light(DIRECTIONAL, (-2.0, 0.5, 1.0), (0.8, 0.85, 1.0), diffuse=0.3, specular=0.0),
    Light(DIRECTIONAL, (0.0, 1.0, -1.5), (1.0, 1.0, 1.0), diffuse=0.4, specular=0.5),
)
DEFAULT_AMBIENT = (0.1, 0.1, 0.1)
#: what ``--background grey`` is: linear 0.18, a photographer's mid grey
GREY = (0.18, 0.18, 0.18)
#: the prefiltered level an environment background is drawn at (a little blurred)
BACKGROUND_LOD = 1.0


def replace_settings(settings: Settings, **changes) -> Settings:
    return replace(settings, **changes)


def _floats(text: str, n: tuple[int, ...], what: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise SpecError(f"{what}: expected numbers separated by commas, got '{text}'") from None
    if len(vals) not in n:
        raise SpecError(f"{what}: expected {' or '.join(map(str, n))} numbers, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise SpecError(f"{what}: numbers must be finite, got '{text}'")
    return vals


def parse_vec3(text: str, what: str) -> tuple[float, float, float]:
    return _floats(text, (3,), what)  # type: ignore[return-value]


def parse_light(spec: str) -> Light:
    """Parse a ``--light`` spec (see the module docstring)."""
    parts = spec.split(":")
    kind = parts[0].lower()
    if kind in ("dir", "sun"):
        kind = DIRECTIONAL
    if kind in ("omni",):
        kind = POINT
    if kind not in LIGHT_TYPES:
        raise SpecError(f"light '{spec}': the type must be directional, point or spot")
    opts = {}
    fields = []
    for p in parts[1:]:
        if "=" in p:
            k, _, v = p.partition("=")
            if k not in ("id", "is"):
                raise SpecError(f"light '{spec}': unknown option '{k}' (id= or is=)")
            opts[k] = _floats(v, (1,), f"light '{spec}' {k}")[0]
        else:
            fields.append(p)
    if not fields:
        raise SpecError(f"light '{spec}': missing the {'direction' if kind == DIRECTIONAL else 'position'}")
    kw = {"diffuse": opts.get("id", 1.0), "specular": opts.get("is", 1.0)}
    vec = parse_vec3(fields[0], f"light '{spec}'")
    rest = fields[1:]
    if kind == SPOT:
        if not rest:
            raise SpecError(f"light '{spec}': a spot needs a position and a direction")
        kw["spot_dir"] = parse_vec3(rest[0], f"light '{spec}' direction")
        rest = rest[1:]
    if rest:
        kw["color"] = parse_vec3(rest[0], f"light '{spec}' colour")
        rest = rest[1:]
    if kind == SPOT and rest:
        kw["inner_deg"], kw["outer_deg"] = _floats(rest[0], (2,), f"light '{spec}' cone angles")
        rest = rest[1:]
    if kind != DIRECTIONAL and rest:
        kw["attenuation"] = parse_vec3(rest[0], f"light '{spec}' attenuation")
        rest = rest[1:]
    if rest:
        raise SpecError(f"light '{spec}': too many fields")
    return Light(kind, vec, **kw)


#: the largest light colour component and intensity (with the material's limits, nothing a light
#: adds up to can overflow the GPU's float32)
LIGHT_LIMIT = 1e4
#: the largest light coordinate the preview uses (float32 holds 3.4e38, but distances are squared)
POSITION_LIMIT = 1e6


def sanitize_light(light: Light) -> tuple[Light, list[str]]:
    """Clamp what a renderer cannot use, with a warning for each change:
    negative, non-finite or huge colours and intensities, negative attenuation, a zero direction,
    inner cone wider than outer."""
    notes = []
    changes = {}
    color = tuple(min(max(c, 0.0), LIGHT_LIMIT) if math.isfinite(c) else 0.0 for c in light.color)
    if color != tuple(light.color):
        changes["color"] = color
        if min(light.color) < 0:
            notes.append("negative light colour clamped to 0")
        if not all(math.isfinite(c) for c in light.color):
            notes.append("non-finite light colour set to 0")
        if any(math.isfinite(c) and c > LIGHT_LIMIT for c in light.color):
            notes.append(f"light colour above {LIGHT_LIMIT:g} clamped")
    for k in ("diffuse", "specular"):
        v = getattr(light, k)
        if not (math.isfinite(v) and 0 <= v <= LIGHT_LIMIT):
            changes[k] = min(v, LIGHT_LIMIT) if math.isfinite(v) and v > 0 else 0.0
            notes.append(f"negative {k} intensity clamped to 0" if v < 0 else f"{k} intensity {v:g} set to "
                         f"{changes[k]:g}")
    if light.type != DIRECTIONAL:
        att = tuple(max(a, 0.0) for a in light.attenuation)
        if att != tuple(light.attenuation):
            notes.append("negative attenuation coefficients clamped to 0")
        if att == (0.0, 0.0, 0.0):
            att = (1.0, 0.0, 0.0)
            notes.append("attenuation 0,0,0 has no meaning; using 1,0,0")
        if att != tuple(light.attenuation):
            changes["attenuation"] = att
    for k in ("vector", "spot_dir"):  # a position of 1e308 is only an overflow in float32: far away is 1e6
        v = getattr(light, k)
        if any(not math.isfinite(c) or abs(c) > POSITION_LIMIT for c in v):
            scale = max(abs(c) for c in v if math.isfinite(c)) if any(math.isfinite(c) for c in v) else 0.0
            fixed = tuple(c * POSITION_LIMIT / scale if math.isfinite(c) and scale > 0 else 0.0 for c in v)
            notes.append(f"light {'position' if k == 'vector' and light.type != DIRECTIONAL else 'direction'} "
                         f"{tuple(v)} brought within {POSITION_LIMIT:g}")
            changes[k] = fixed
            light = replace(light, **{k: fixed})
    if light.type in (DIRECTIONAL, SPOT):
        v = light.vector if light.type == DIRECTIONAL else light.spot_dir
        if math.hypot(*v) == 0.0:
            notes.append("zero light direction; using 0,0,1" if light.type == DIRECTIONAL
                         else "zero spot direction; using 0,0,-1")
            changes["vector" if light.type == DIRECTIONAL else "spot_dir"] = (
                (0.0, 0.0, 1.0) if light.type == DIRECTIONAL else (0.0, 0.0, -1.0))
    if light.type == SPOT:
        inner = min(max(light.inner_deg, 0.0), 90.0)
        outer = min(max(light.outer_deg, inner), 90.0)
        if (inner, outer) != (light.inner_deg, light.outer_deg):
            notes.append(f"spot cone {light.inner_deg:g},{light.outer_deg:g} clamped to {inner:g},{outer:g}")
            changes["inner_deg"], changes["outer_deg"] = inner, outer
    return (replace(light, **changes) if changes else light), notes
