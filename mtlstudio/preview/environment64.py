"""The ground truth of environment lighting: Monte-Carlo integrals of the environment against each
BRDF, importance-sampled (Hammersley points, so every run gives the same numbers), in float64, over
the full-resolution environment.  The GPU's prefiltered split-sum path (``prefilter.py``,
``shaders/environment.glsl``) is tested against these, and ``--reference`` renders with them.

* ``irradiance(env, N)``: E / pi, what a white Lambertian surface reflects (cosine-weighted samples);
* ``prefiltered(env, R, roughness)``: the GGX-weighted mean radiance about R (Karis' prefilter
  integral, N = V = R), what a Blinn-Phong reflection map blurred by ``sharpness`` shows;
* ``usd_surface(N, V, env, ...)``: the whole UsdPreviewSurface BRDF of usdpreviewsurface.glsl
  (diffuse with its 1 - F, the GGX lobe, the clearcoat lobe) integrated against the environment.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.preview import surface64 as s64
from mtlstudio.preview.environment import Environment, radiance
from mtlstudio.preview.prefilter import ggx_half_vectors, hammersley, tangent_frames

#: samples per pixel and lobe of the reference (the tests' tolerance is set for this many)
SAMPLES = 256
CHUNK = 2048


def _cosine_local(samples: int) -> np.ndarray:
    xi = hammersley(samples)
    phi = 2.0 * math.pi * xi[:, 0]
    st, ct = np.sqrt(xi[:, 1]), np.sqrt(1.0 - xi[:, 1])
    return np.stack([st * np.cos(phi), st * np.sin(phi), ct], axis=1)


def _world(local, n):
    """Local directions (s, 3) about each unit vector of ``n`` (p, 3): (p, s, 3)."""
    t, b = tangent_frames(n)
    return t[:, None, :] * local[None, :, 0:1] + b[:, None, :] * local[None, :, 1:2] + n[:, None, :] * local[None, :, 2:3]


def _chunks(n: int):
    for s in range(0, n, CHUNK):
        yield slice(s, min(n, s + CHUNK))


def irradiance(env: Environment, N, samples: int = SAMPLES) -> np.ndarray:
    """E / pi at unit normals N (p, 3): the mean of cosine-distributed radiance samples."""
    N = np.asarray(N, np.float64)
    local = _cosine_local(samples)
    out = np.zeros(N.shape)
    for c in _chunks(len(N)):
        out[c] = radiance(env, _world(local, N[c])).mean(axis=1)
    return out


def prefiltered(env: Environment, R, roughness: float, samples: int = SAMPLES) -> np.ndarray:
    """The N.L-weighted mean radiance of GGX-reflected directions about R (p, 3), N = V = R."""
    R = np.asarray(R, np.float64)
    if roughness <= 0.0:
        return radiance(env, R)
    h = ggx_half_vectors(roughness, hammersley(samples))
    local = 2.0 * h[:, 2:3] * h - np.array([0.0, 0.0, 1.0])
    w = np.maximum(local[:, 2], 0.0)
    out = np.zeros(R.shape)
    for c in _chunks(len(R)):
        out[c] = np.einsum("psk,s->pk", radiance(env, _world(local, R[c])), w) / max(w.sum(), 1e-12)
    return out


def _ggx_lobe(env, N, V, roughness, xi, fresnel):
    """Sum over GGX samples of F Vis 4 (N.L)(V.H) / (N.H) x radiance: (p, 3); ``fresnel(vh)`` gives
    F (p, s, 3 or 1)."""
    r = np.broadcast_to(np.asarray(roughness, np.float64), (len(N),))
    out = np.zeros(N.shape)
    for value in np.unique(r):  # (a texture gives every pixel its own roughness: grouped)
        sel = np.nonzero(r == value)[0]
        h = _world(ggx_half_vectors(value, xi), N[sel])
        v = V[sel][:, None, :]
        vh = np.sum(v * h, axis=-1)
        L = 2.0 * vh[..., None] * h - v
        nl = np.sum(L * N[sel][:, None, :], axis=-1)
        nh = np.sum(h * N[sel][:, None, :], axis=-1)
        nv = np.maximum(np.sum(V[sel] * N[sel], axis=-1), 0.0)[:, None]
        g = np.where(nl > 0.0, s64.visibility(value, nl, nv) * 4.0 * nl * np.maximum(vh, 0.0)
                     / np.maximum(nh, 1e-12), 0.0)
        out[sel] = np.mean(fresnel(np.maximum(vh, 0.0), sel) * g[..., None] * radiance(env, L), axis=1)
    return out


def usd_surface(N, V, env: Environment, *, diffuse, specular, metallic, roughness, clearcoat, clearcoat_roughness,
                ior, occlusion, specular_workflow, samples: int = SAMPLES) -> np.ndarray:
    """What the environment gives a UsdPreviewSurface toward V at each pixel, (p, 3): every input
    an array over the pixels (as ``surface64.shade`` takes them)."""
    N, V = np.asarray(N, np.float64), np.asarray(V, np.float64)
    diffuse = np.asarray(diffuse, np.float64)
    F0, F90 = s64.fresnel_colors(diffuse, specular, metallic, ior, specular_workflow)
    keep = np.where(np.asarray(specular_workflow, bool), 1.0, 1.0 - np.asarray(metallic, np.float64))[:, None]
    occ = np.asarray(occlusion, np.float64)[:, None]
    xi = hammersley(samples)
    cos_local = _cosine_local(samples)
    out = np.zeros(N.shape)
    for c in _chunks(len(N)):
        n, v = N[c], V[c]
        L = _world(cos_local, n)
        h = L + v[:, None, :]
        h /= np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
        fr = s64.schlick(np.maximum(np.sum(h * v[:, None, :], axis=-1), 0.0))[..., None]
        F = F0[c][:, None, :] + (F90[c] - F0[c])[:, None, :] * fr
        lit = np.mean((1.0 - F) * radiance(env, L), axis=1)
        part = diffuse[c] * keep[c] * lit

        def base_fresnel(vh, sel, c=c):
            f = s64.schlick(vh)[..., None]
            return F0[c][sel][:, None, :] + (F90[c][sel] - F0[c][sel])[:, None, :] * f

        part = part + _ggx_lobe(env, n, v, np.asarray(roughness, np.float64)[c], xi, base_fresnel)
        cc = np.asarray(clearcoat, np.float64)[c]
        if np.any(cc > 0.0):
            coat = _ggx_lobe(env, n, v, np.asarray(clearcoat_roughness, np.float64)[c], xi,
                             lambda vh, sel: (s64.CLEARCOAT_F0 + (1.0 - s64.CLEARCOAT_F0) * s64.schlick(vh))[..., None])
            part = part + np.where(cc > 0.0, cc, 0.0)[:, None] * coat
        out[c] = part * occ[c]
    return out
