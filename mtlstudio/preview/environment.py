"""Environment light as plain data: an equirectangular (lat-long) HDR image of the radiance that
reaches the object from every direction, with its rotation about +Y and its intensity.

Directions are world space, +Y up, as the OpenEXR specification's latitude-longitude maps (and
so UsdLux's DomeLight, Blender and usdview) have them: ``u`` (columns) goes once round the horizon
with longitude pi at the left edge, 0 at the centre (+Z) and pi/2 a quarter across (+X); ``v``
(rows, row 0 at the top) from the zenith (+Y) to the nadir (-Y)::

    d(u, v) = (sin(theta) sin(lon), cos(theta), sin(theta) cos(lon)),  lon = pi (1 - 2u), theta = pi v

The default camera (at +Z) sees the image's left and right edges behind the object.

``studio_environment()`` is made in code (a soft gradient dome, a floor bounce and three softboxes
placed like the studio rig's key, fill and rim lights: deterministic, no file); ``read_environment``
reads a ``.hdr`` / ``.exr`` file with OpenImageIO, reduced to at most ``MAX_WIDTH`` wide, with
NaN, infinite and negative texels clamped (never spread by the filters that follow).
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass, replace

import numpy as np

#: the widest lat-long image kept (wider files are halved as they are read)
MAX_WIDTH = 2048
#: the brightest texel kept (what a half-float EXR holds); infinite texels become this
RADIANCE_LIMIT = 65504.0
STUDIO = "studio"
NONE = "none"


@dataclass(frozen=True, eq=False)
class Environment:
    """A lat-long radiance image (``pixels``: float32 (h, w, 3), finite, >= 0, row 0 at the top)
    and how it is placed: ``rotate`` degrees about +Y, ``intensity`` times."""

    pixels: np.ndarray
    name: str = STUDIO
    rotate: float = 0.0
    intensity: float = 1.0
    notes: tuple = ()

    @property
    def digest(self) -> str:
        """A hash of the pixels: the key of every cache made from them (prefiltered maps, textures)."""
        d = self.__dict__.get("_digest")
        if d is None:
            h = hashlib.sha1(np.ascontiguousarray(self.pixels, np.float32).tobytes())
            h.update(repr(self.pixels.shape).encode())
            d = h.hexdigest()[:20]
            object.__setattr__(self, "_digest", d)
        return d

    def placed(self, rotate: float = 0.0, intensity: float = 1.0) -> "Environment":
        """The same pixels, rotated and scaled (the digest is kept: nothing is prefiltered again)."""
        out = replace(self, rotate=float(rotate), intensity=float(intensity))
        object.__setattr__(out, "_digest", self.digest)
        return out

    def rotation(self) -> np.ndarray:
        """The 3 x 3 matrix taking a world direction to the direction looked up in ``pixels``."""
        return rotation_about_y(-self.rotate)


def rotation_about_y(deg: float) -> np.ndarray:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def directions(width: int, height: int) -> np.ndarray:
    """The world direction of every texel centre of a (height, width) lat-long image: (h, w, 3)."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    lon = math.pi * (1.0 - 2.0 * u)
    theta = math.pi * v
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    return np.stack([st * np.sin(lon)[None, :], np.broadcast_to(ct, (height, width)),
                     st * np.cos(lon)[None, :]], axis=-1)


def texel_solid_angles(width: int, height: int) -> np.ndarray:
    """The solid angle of each row's texels, (h,): (2 pi / w)(cos theta0 - cos theta1)."""
    edges = np.cos(math.pi * np.arange(height + 1) / height)
    return (2.0 * math.pi / width) * (edges[:-1] - edges[1:])


def uv_of(d) -> np.ndarray:
    """(u, v) of unit directions (..., 3); the poles (and a zero vector) read u = 1/2."""
    d = np.asarray(d, np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    flat = np.abs(x) + np.abs(z) < 1e-12
    u = 0.5 - np.where(flat, 0.0, np.arctan2(x, z)) / (2.0 * math.pi)
    v = np.arccos(np.clip(y, -1.0, 1.0)) / math.pi
    return np.stack([u, v], axis=-1)


def bilinear(pixels: np.ndarray, uv, wrap_u: bool = True) -> np.ndarray:
    """Bilinear lookup in a lat-long image: wraps round in u, clamps at the poles in v (as the GPU's
    texture does: repeat in s, clamp to edge in t), texel centres at (i + 1/2) / n; with
    ``wrap_u=False`` clamped in u too (a plain image: a sphere map, a cube face)."""
    h, w = pixels.shape[:2]
    x = uv[..., 0] * w - 0.5
    if not wrap_u:
        x = np.clip(x, 0.0, w - 1.0)
    y = np.clip(uv[..., 1] * h - 0.5, 0.0, h - 1.0)
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = (x - x0)[..., None]
    fy = (y - y0)[..., None]
    xa = np.mod(x0.astype(np.int64), w)
    xb = np.mod(xa + 1, w) if wrap_u else np.minimum(xa + 1, w - 1)
    ya = y0.astype(np.int64)
    yb = np.minimum(ya + 1, h - 1)
    p = pixels
    return (p[ya, xa] * (1 - fx) + p[ya, xb] * fx) * (1 - fy) + (p[yb, xa] * (1 - fx) + p[yb, xb] * fx) * fy


def radiance(env: Environment, d) -> np.ndarray:
    """The environment's radiance toward world directions ``d`` (..., 3): rotation and intensity
    applied, bilinear in the full image (the float64 reference's lookup)."""
    looked = np.asarray(d, np.float64) @ env.rotation().T
    return bilinear(np.asarray(env.pixels, np.float64), uv_of(looked)) * env.intensity


# -- the studio environment ------------------------------------------------------------------

#: the softboxes of ``studio``: (direction toward it, half width and half height in degrees,
#: radiance): placed like DEFAULT_LIGHTS' key (upper right front), fill (left) and rim (above, behind)
SOFTBOXES = (((1.0, 1.0, 2.0), 16.0, 11.0, (3.2, 3.1, 3.0)),
             ((-2.0, 0.5, 1.0), 20.0, 14.0, (1.0, 1.05, 1.15)),
             ((0.0, 1.0, -1.5), 26.0, 7.0, (2.0, 2.0, 2.0)))
SKY_HORIZON = np.array([0.16, 0.165, 0.18])
SKY_ZENITH = np.array([0.24, 0.25, 0.28])
FLOOR = np.array([0.07, 0.062, 0.055])
FEATHER_DEG = 2.5


def _smooth(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def studio_radiance(d: np.ndarray) -> np.ndarray:
    """The studio environment's radiance toward unit directions ``d`` (..., 3), float64."""
    y = d[..., 1]
    sky = SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) * np.sqrt(np.clip(y, 0.0, 1.0))[..., None]
    out = FLOOR + (sky - FLOOR) * _smooth(-0.04, 0.04, y)[..., None]
    for toward, half_w, half_h, rgb in SOFTBOXES:
        c = np.asarray(toward, np.float64) / np.linalg.norm(toward)
        right = np.cross(c, (0.0, 1.0, 0.0))
        right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([1.0, 0.0, 0.0])
        up = np.cross(right, c)
        facing = d @ c
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.degrees(np.arctan2(d @ right, facing))
            b = np.degrees(np.arctan2(d @ up, facing))
        inside = _smooth(half_w + FEATHER_DEG, half_w - FEATHER_DEG, np.abs(a)) * \
            _smooth(half_h + FEATHER_DEG, half_h - FEATHER_DEG, np.abs(b))
        out = out + np.where(facing > 0.0, inside, 0.0)[..., None] * np.asarray(rgb)
    return out


def studio_environment(width: int = 512) -> Environment:
    """The procedural studio environment, ``width`` x ``width / 2``, each texel the mean of 3 x 3
    samples (soft edges)."""
    h = width // 2
    k = 3
    fine = studio_radiance(directions(width * k, h * k))
    px = fine.reshape(h, k, width, k, 3).mean(axis=(1, 3))
    return Environment(px.astype(np.float32), STUDIO)


def uniform_environment(rgb=(1.0, 1.0, 1.0), width: int = 64, name: str = "uniform") -> Environment:
    """The same radiance from every direction (a white furnace)."""
    px = np.broadcast_to(np.asarray(rgb, np.float32), (width // 2, width, 3)).copy()
    return Environment(px, name)


# -- files -----------------------------------------------------------------------------------

ENV_SUFFIXES = (".hdr", ".exr")


def clean_radiance(px: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Finite, non-negative float32 radiance; a note for each kind of texel changed."""
    px = np.asarray(px, np.float32)
    notes = []
    bad = ~np.isfinite(px)
    if bad.any():
        notes.append(f"{int(bad.any(axis=-1).sum())} texels not finite (NaN or infinite): NaN read as 0, "
                     f"infinity as {RADIANCE_LIMIT:g}")
        px = np.nan_to_num(px, nan=0.0, posinf=RADIANCE_LIMIT, neginf=0.0)
    neg = px < 0
    if neg.any():
        notes.append(f"{int(neg.any(axis=-1).sum())} texels negative: clamped to 0")
    px = np.clip(px, 0.0, RADIANCE_LIMIT)
    return np.ascontiguousarray(px, np.float32), notes


def read_environment(path: str) -> Environment:
    """A lat-long ``.hdr`` / ``.exr`` file as an ``Environment`` (``OSError`` when it cannot be
    read; ``ValueError`` when it is not a 2:1 image of radiance)."""
    from mtlstudio.images import read_image
    from mtlstudio.mtl.resolver import open_input

    if os.path.splitext(path)[1].lower() not in ENV_SUFFIXES:
        raise ValueError(f"{path}: an environment is an equirectangular .hdr or .exr file")
    open_input(path).close()  # (a regular file within the size limit, or a clear OSError; not read twice)
    image = read_image(path, max_size=MAX_WIDTH)
    h, w = image.pixels.shape[:2]
    if w < 8 or h < 4 or abs(w - 2 * h) > max(2, w // 50):
        raise ValueError(f"{path}: an environment is an equirectangular (lat-long) image twice as wide as "
                         f"high, this one is {w} x {h}")
    px = np.asarray(image.pixels[::-1, :, :3], np.float32)  # (read_image: row 0 at the bottom)
    if not image.is_float:
        from mtlstudio.images import srgb_to_linear

        px = srgb_to_linear(px / 255.0 if image.pixels.dtype == np.uint8 else px).astype(np.float32)
    px, notes = clean_radiance(px)
    return Environment(px, os.path.basename(path), notes=tuple(notes))


def environment_of(spec, rotate: float = 0.0, intensity: float = 1.0) -> Environment | None:
    """``--env`` as an ``Environment``: ``studio``, ``none`` (None) or a file's path; an
    ``Environment`` is placed as asked."""
    if spec is None or spec == NONE:
        return None
    if isinstance(spec, Environment):
        return spec.placed(rotate, intensity) if (rotate, intensity) != (0.0, 1.0) else spec
    base = studio() if spec == STUDIO else read_environment(spec)
    return base.placed(rotate, intensity)


_STUDIO = None
#: change when the studio's design changes (its cached pixels are then made again)
STUDIO_VERSION = 2
CACHE_ENV = "MTLSTUDIO_CACHE_DIR"


def cache_dir() -> str:
    """Where environments and their prefiltered maps are cached: ``$MTLSTUDIO_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/mtlstudio``, else ``~/.cache/mtlstudio``."""
    d = os.environ.get(CACHE_ENV)
    if d:
        return d
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "mtlstudio")


def write_cache(path: str, write) -> None:
    """``write(file)`` into a temporary name renamed to ``path``; a cache that cannot be written is
    no error (a read-only home, a full disk)."""
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(tmp, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass


def studio() -> Environment:
    """The studio environment, made once (about a second) and cached on disk; then read (milliseconds)."""
    global _STUDIO
    if _STUDIO is None:
        path = os.path.join(cache_dir(), f"studio-v{STUDIO_VERSION}.npy")
        px = None
        try:
            if os.path.isfile(path) and os.path.getsize(path) < 8 * 2 ** 20:
                px = np.load(path, allow_pickle=False)
                if px.shape != (256, 512, 3) or px.dtype != np.float32 or not np.isfinite(px).all():
                    px = None
        except (OSError, ValueError):
            px = None
        if px is None:
            px = studio_environment().pixels
            write_cache(path, lambda f: np.save(f, px))
        _STUDIO = Environment(np.ascontiguousarray(px), STUDIO)
    return _STUDIO
