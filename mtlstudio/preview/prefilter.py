"""An environment made ready for real-time lighting (the split-sum approximation), once per
environment, in numpy, cached in memory and on disk.

* ``radiance`` levels: the environment convolved with the GGX lobe of roughness ``i / (n - 1)`` at
  level ``i`` (a lat-long mip chain, ``size`` wide at level 0, halving), each texel the
  importance-sampled integral of Karis [1] (N = V = R, weighted by N.L) with filtered importance
  sampling [2] (each sample reads the source's mip level its solid angle covers: few samples, no
  fireflies);
* ``irradiance``: E / pi, the radiance a white Lambertian surface reflects, per normal direction
  (the cosine convolution, summed exactly over a reduced copy of the source);
* ``dfg_table``: the split-sum's second factor [1, 3] for the BRDF of usdpreviewsurface.glsl
  (Schlick-Smith visibility k = alpha / 2, alpha = roughness^2): specular = prefiltered radiance x
  (F0 A + F90 B); and C, the cosine-weighted mean of Schlick's (1 - E.H)^5, which scales the
  diffuse lobe's (1 - F).

[1] B. Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013 course notes.
[2] J. Krivanek, M. Colbert, "Real-time shading with filtered importance sampling", EGSR 2008.
[3] The Khronos glTF-Sample-Viewer, source/shaders/ibl.glsl and its BRDF LUT; Filament's
    documentation, section 5.3 "Image based lights".
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mtlstudio.preview.environment import Environment, bilinear, cache_dir, directions, texel_solid_angles, uv_of
from mtlstudio.preview.environment import write_cache
from mtlstudio.preview.surface64 import ROUGHNESS_MIN, visibility

CACHE_VERSION = 3
#: added to the filtered-importance-sampling level (Krivanek and Colbert suggest 1; measured against
#: the Monte-Carlo truth over the studio environment, 0 is closer at every roughness)
LOD_BIAS = 0.0


@dataclass(frozen=True)
class EnvKnobs:
    """What the prefiltered environment costs and how close it comes (``bench accuracy`` measures
    each against the Monte-Carlo ground truth)."""

    size: int = 256  # width of the radiance chain's level 0 (the sharpest reflection)
    levels: int = 6  # roughness levels: level i holds roughness i / (levels - 1)
    samples: int = 64  # GGX samples per texel of level 1 (level i has 2^(i-1) times as many: its texels are fewer)
    irradiance: int = 32  # width of the irradiance map
    lut: int = 32  # the DFG table is lut x lut


DEFAULT_KNOBS = EnvKnobs()


def level_count(k: EnvKnobs) -> int:
    """The roughness levels the chain has: as asked, but no level under 4 x 2 texels."""
    return max(1, min(k.levels, int(math.log2(max(k.size, 4))) - 1))


def level_width(k: EnvKnobs, i: int) -> int:
    return k.size >> i


@dataclass(frozen=True, eq=False)
class Prefiltered:
    levels: tuple  # float32 (h_i, w_i, 3) lat-long images, level i roughness i / (n - 1)
    irradiance: np.ndarray  # float32 (h, w, 3): E / pi per normal direction
    knobs: EnvKnobs
    digest: str


def hammersley(n: int) -> np.ndarray:
    """n points of the Hammersley set in [0, 1)^2: (i / n, radical inverse of i in base 2)."""
    i = np.arange(n, dtype=np.uint64)
    bits = i.copy()
    bits = ((bits << np.uint64(16)) | (bits >> np.uint64(16))) & np.uint64(0xFFFFFFFF)
    bits = ((bits & np.uint64(0x55555555)) << np.uint64(1)) | ((bits & np.uint64(0xAAAAAAAA)) >> np.uint64(1))
    bits = ((bits & np.uint64(0x33333333)) << np.uint64(2)) | ((bits & np.uint64(0xCCCCCCCC)) >> np.uint64(2))
    bits = ((bits & np.uint64(0x0F0F0F0F)) << np.uint64(4)) | ((bits & np.uint64(0xF0F0F0F0)) >> np.uint64(4))
    bits = ((bits & np.uint64(0x00FF00FF)) << np.uint64(8)) | ((bits & np.uint64(0xFF00FF00)) >> np.uint64(8))
    return np.stack([(i.astype(np.float64) + 0.5) / n, bits.astype(np.float64) / 2.0 ** 32], axis=1)


def ggx_half_vectors(roughness: float, xi: np.ndarray) -> np.ndarray:
    """Half vectors about +Z distributed as D(h) cos(h) for GGX alpha = roughness^2, (n, 3)."""
    r = max(float(roughness), ROUGHNESS_MIN)
    a2 = r ** 4
    phi = 2.0 * math.pi * xi[:, 0]
    cos_t = np.sqrt((1.0 - xi[:, 1]) / (1.0 + (a2 - 1.0) * xi[:, 1]))
    sin_t = np.sqrt(np.maximum(1.0 - cos_t * cos_t, 0.0))
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)


def tangent_frames(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing each unit normal of ``n`` (..., 3) to a right-handed frame."""
    up = np.where((np.abs(n[..., 1]) < 0.999)[..., None], np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    t = np.cross(up, n)
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    return t, np.cross(n, t)


def mip_chain(px: np.ndarray) -> list[np.ndarray]:
    """Box-filtered halvings of a lat-long image down to 8 x 4 (float64)."""
    chain = [np.asarray(px, np.float64)]
    while chain[-1].shape[1] > 8 and chain[-1].shape[0] > 4:
        p = chain[-1]
        h, w = p.shape[0] // 2 * 2, p.shape[1] // 2 * 2
        chain.append(0.25 * (p[0:h:2, 0:w:2] + p[1:h:2, 0:w:2] + p[0:h:2, 1:w:2] + p[1:h:2, 1:w:2]))
    return chain


def chain_lookup(chain, uv, lod: float) -> np.ndarray:
    """Trilinear lookup in a mip chain at a fractional level."""
    lod = min(max(lod, 0.0), len(chain) - 1.0)
    lo = int(math.floor(lod))
    hi = min(lo + 1, len(chain) - 1)
    f = lod - lo
    a = bilinear(chain[lo], uv)
    return a if f == 0.0 or hi == lo else a * (1.0 - f) + bilinear(chain[hi], uv) * f


def resized(px: np.ndarray, width: int) -> np.ndarray:
    """A lat-long image brought to ``width`` x ``width / 2``: box halvings while it is twice as
    wide or more, then bilinear at the new texel centres."""
    chain = mip_chain(px)
    src = next((c for c in chain if c.shape[1] < 2 * width), chain[-1])
    if src.shape[1] == width:
        return src
    return bilinear(src, uv_of(directions(width, width // 2)))


def prefilter_level(chain, size: int, roughness: float, samples: int) -> np.ndarray:
    """One level of the radiance chain: (size / 2, size, 3)."""
    dirs = directions(size, size // 2).reshape(-1, 3)
    if roughness <= 0.0:
        return resized(chain[0], size).astype(np.float32)
    t, b = tangent_frames(dirs)
    h = ggx_half_vectors(roughness, hammersley(samples))
    local_l = 2.0 * h[:, 2:3] * h - np.array([0.0, 0.0, 1.0])  # reflect(-N, H) about +Z
    n_dot_l = local_l[:, 2]
    r = max(roughness, ROUGHNESS_MIN)
    a2 = r ** 4
    c = h[:, 2]
    d = a2 / (math.pi * ((1.0 - c) * (1.0 + c) + a2 * c * c) ** 2)
    pdf = d / 4.0  # (V = N: the pdf of L is D(h) (N.H) / (4 V.H) = D / 4)
    src_h, src_w = chain[0].shape[:2]
    texel = 4.0 * math.pi / (src_w * src_h)
    acc = np.zeros((len(dirs), 3))
    weight = 0.0
    for k in np.nonzero(n_dot_l > 0.0)[0]:
        lod = 0.5 * math.log2(max(1.0 / (samples * pdf[k]) / texel, 1e-12)) + LOD_BIAS
        ld = t * local_l[k, 0] + b * local_l[k, 1] + dirs * local_l[k, 2]
        acc += chain_lookup(chain, uv_of(ld), lod) * n_dot_l[k]
        weight += n_dot_l[k]
    return (acc / max(weight, 1e-12)).reshape(size // 2, size, 3).astype(np.float32)


def irradiance_map(chain, width: int) -> np.ndarray:
    """E / pi per normal direction, (width / 2, width, 3): the exact cosine-weighted sum over a
    copy of the source reduced to 64 x 32."""
    src = resized(chain[0], 64)
    sh, sw = src.shape[:2]
    ldirs = directions(sw, sh).reshape(-1, 3)
    weights = (np.repeat(texel_solid_angles(sw, sh), sw) / math.pi)[:, None] * src.reshape(-1, 3)
    ndirs = directions(width, width // 2).reshape(-1, 3)
    out = np.empty((len(ndirs), 3))
    for s in range(0, len(ndirs), 1024):
        cos = np.maximum(ndirs[s:s + 1024] @ ldirs.T, 0.0)
        out[s:s + 1024] = cos @ weights
    return out.reshape(width // 2, width, 3).astype(np.float32)


def compute(env: Environment, knobs: EnvKnobs = DEFAULT_KNOBS) -> Prefiltered:
    """The prefiltered environment, computed (no cache)."""
    source = env.pixels
    if source.shape[1] > 4 * knobs.size:  # (the sharpest level is ``size`` wide: more is only cost)
        source = resized(source, 4 * knobs.size)
    chain = mip_chain(source)
    n = level_count(knobs)
    levels = []
    for i in range(n):
        w = level_width(knobs, i)
        levels.append(prefilter_level(chain, w, i / (n - 1) if n > 1 else 0.0, knobs.samples << max(i - 1, 0)))
    return Prefiltered(tuple(levels), irradiance_map(chain, knobs.irradiance), knobs, env.digest)


_MEMORY: dict = {}


def prefiltered(env: Environment, knobs: EnvKnobs = DEFAULT_KNOBS) -> Prefiltered:
    """The prefiltered environment: from this process's memory, else from the disk cache (shared by
    batch workers and later runs), else computed and stored in both."""
    key = (env.digest, knobs)
    hit = _MEMORY.get(key)
    if hit is None:
        hit = _load(env.digest, knobs)
        if hit is None:
            hit = compute(env, knobs)
            _store(hit)
        if len(_MEMORY) > 8:
            _MEMORY.pop(next(iter(_MEMORY)))
        _MEMORY[key] = hit
    return hit


def _cache_path(digest: str, k: EnvKnobs) -> str:
    name = f"env-v{CACHE_VERSION}-{digest}-{k.size}-{k.levels}-{k.samples}-{k.irradiance}.npz"
    return os.path.join(cache_dir(), name)


def _load(digest: str, k: EnvKnobs) -> Prefiltered | None:
    """A cached prefiltered environment, or None (absent, or not what was stored: recomputed)."""
    path = _cache_path(digest, k)
    try:
        if not os.path.isfile(path) or os.path.getsize(path) > 256 * 2 ** 20:
            return None
        with np.load(path, allow_pickle=False) as z:
            levels = tuple(np.asarray(z[f"level{i}"], np.float32) for i in range(level_count(k)))
            irr = np.asarray(z["irradiance"], np.float32)
    except (OSError, KeyError, ValueError):
        return None
    shapes_ok = all(lv.shape == (level_width(k, i) // 2, level_width(k, i), 3) for i, lv in enumerate(levels))
    if not shapes_ok or irr.shape != (k.irradiance // 2, k.irradiance, 3) or \
            not all(np.isfinite(lv).all() and (lv >= 0).all() for lv in (*levels, irr)):
        return None
    return Prefiltered(levels, irr, k, digest)


def _store(p: Prefiltered) -> None:
    write_cache(_cache_path(p.digest, p.knobs),
                lambda f: np.savez(f, irradiance=p.irradiance, **{f"level{i}": lv for i, lv in enumerate(p.levels)}))


@lru_cache(maxsize=8)
def dfg_table(size: int = DEFAULT_KNOBS.lut, samples: int = 512) -> np.ndarray:
    """float32 (size, size, 4): rows roughness, columns N.V, both at texel centres (i + 1/2) / size;
    channels A, B (specular = prefiltered x (F0 A + F90 B)), C (the diffuse lobe's mean Fresnel
    weight), 0."""
    nv = (np.arange(size) + 0.5) / size
    rough = (np.arange(size) + 0.5) / size
    xi = hammersley(samples)
    out = np.zeros((size, size, 4))
    v = np.stack([np.sqrt(1.0 - nv * nv), np.zeros(size), nv], axis=1)  # (size, 3), N = +Z
    for i, r in enumerate(rough):
        h = ggx_half_vectors(r, xi)  # (s, 3)
        vh = v @ h.T  # (size, s)
        nh = h[:, 2][None, :]
        nl = 2.0 * vh * nh - v[:, 2:3]  # (L = 2 (V.H) H - V).z
        vh_c = np.maximum(vh, 0.0)
        g = np.where(nl > 0.0, visibility(r, nl, v[:, 2:3]) * 4.0 * nl * vh_c / np.maximum(nh, 1e-12), 0.0)
        fc = (1.0 - vh_c) ** 5
        out[i, :, 0] = ((1.0 - fc) * g).mean(axis=1)
        out[i, :, 1] = (fc * g).mean(axis=1)
    # C: cosine-weighted L (independent of roughness), H = normalize(L + V)
    phi = 2.0 * math.pi * xi[:, 0]
    ct = np.sqrt(1.0 - xi[:, 1])
    st = np.sqrt(xi[:, 1])
    lds = np.stack([st * np.cos(phi), st * np.sin(phi), ct], axis=1)
    hv = v[:, None, :] + lds[None, :, :]
    hv /= np.linalg.norm(hv, axis=-1, keepdims=True)
    vh = np.maximum(np.sum(hv * v[:, None, :], axis=-1), 0.0)
    out[:, :, 2] = ((1.0 - vh) ** 5).mean(axis=1)[None, :]
    return out.astype(np.float32)


def dominant_direction(N, R, roughness):
    """Where a rough lobe's light comes from (environment.glsl's dominant_direction):
    normalize(mix(R, N, roughness^2)) (Lagarde and de Rousiers 2014)."""
    a = np.clip(np.asarray(roughness, np.float64), 0.0, 1.0) ** 2
    d = np.asarray(R, np.float64) * (1.0 - a)[..., None] + np.asarray(N, np.float64) * a[..., None]
    return d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-300)


def split_sum(pref: Prefiltered, R, roughness) -> np.ndarray:
    """The GPU's prefiltered lookup in float64: the radiance chain at world directions ``R`` (already
    rotated into the environment's frame), trilinear between roughness levels."""
    n = len(pref.levels)
    lod = np.clip(np.asarray(roughness, np.float64), 0.0, 1.0) * (n - 1)
    uv = uv_of(R)
    out = np.zeros(np.shape(R))
    for i, level in enumerate(pref.levels):
        w = np.clip(1.0 - np.abs(lod - i), 0.0, 1.0)  # (the two levels about lod, linearly)
        if np.any(w > 0):
            out += bilinear(np.asarray(level, np.float64), uv) * w[..., None]
    return out
