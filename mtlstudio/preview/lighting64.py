"""Float64 twins of ``shaders/lighting.glsl`` and ``shaders/lights.glsl``, vectorised with numpy.

Each function takes arrays whose last axis is xyz (broadcasting over the
rest) and follows the GLSL line by line, guards included, so tests can run
both over the same tables and compare.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.preview.transforms import safe_unit

ATT_MIN_DENOM = 1e-4


def dot(a, b):
    return np.sum(a * b, axis=-1)


def safe_normalize(v):
    v = np.asarray(v, np.float64)
    l2 = dot(v, v)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = v / np.sqrt(l2)
    return np.where(l2 > 1e-30, out, 0.0)


def spec_pow(x, n):
    x = np.asarray(x, np.float64)
    n = np.broadcast_to(np.asarray(n, np.float64), x.shape)
    xc = np.clip(x, 1e-300, 1.0)
    with np.errstate(under="ignore", over="ignore"):
        p = np.exp2(n * np.log2(xc))
    return np.where(n <= 0.0, 1.0, np.where(x <= 0.0, 0.0, p))


def lambert(N, L):
    return np.maximum(dot(N, L), 0.0)


def reflect(I, N):
    return I - 2.0 * dot(N, I)[..., None] * N


def blinn_phong_spec(N, L, V, Ns):
    H = safe_normalize(L + V)
    return np.where(dot(N, L) <= 0.0, 0.0, spec_pow(dot(N, H), Ns))


def phong_spec(N, L, V, Ns):
    R = reflect(-L, N)
    return np.where(dot(N, L) <= 0.0, 0.0, spec_pow(dot(R, V), Ns))


def energy_factor(Ns):
    return (np.asarray(Ns, np.float64) + 8.0) / (8.0 * math.pi)


def attenuation(k, d):
    k = np.asarray(k, np.float64)
    d = np.asarray(d, np.float64)
    return 1.0 / np.maximum(k[..., 0] + k[..., 1] * d + k[..., 2] * d * d, ATT_MIN_DENOM)


def smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def spot_factor(L, D, cos_inner, cos_outer):
    c = dot(-L, D)
    width = cos_inner - cos_outer
    if width <= 1e-6:
        return np.where(c >= cos_outer, 1.0, 0.0)
    return smoothstep(cos_outer, cos_inner, c)


def specular_term(N, L, V, Ns, model="blinn-phong", energy=False):
    s = phong_spec(N, L, V, Ns) if model == "phong" else blinn_phong_spec(N, L, V, Ns)
    if energy:
        s = s * energy_factor(Ns)
    return s


def light_ray(P, lt, shape):
    """``(L, att)`` of one light at points P: the unit direction toward it, (..., 3), and its
    attenuation (with the spot falloff), 1 or (..., 1): as lights.glsl's loops compute them."""
    if lt.type == "directional":
        return np.broadcast_to(safe_unit(lt.vector), shape), 1.0
    to_light = np.asarray(lt.vector, np.float64) - P
    L = safe_normalize(to_light)
    att = attenuation(lt.attenuation, np.linalg.norm(to_light, axis=-1))
    if lt.type == "spot":
        att = att * spot_factor(L, safe_unit(lt.spot_dir), math.cos(math.radians(lt.inner_deg)),
                                math.cos(math.radians(lt.outer_deg)))
    return L, np.asarray(att)[..., None]


def accumulate_lights(P, N, V, Ns, lights, *, specular=True, model="blinn-phong", energy=False):
    """``(diffuse, specular)`` light sums, each (..., 3): the twin of ``accumulate_lights`` in lights.glsl."""
    shape = np.broadcast_shapes(np.shape(P), np.shape(N))
    diffuse = np.zeros(shape)
    spec = np.zeros(shape)
    for lt in lights:
        Id = np.asarray(lt.Id, np.float64)
        Is = np.asarray(lt.Is, np.float64)
        L, att = light_ray(P, lt, shape)
        with np.errstate(under="ignore"):  # tiny highlights (Ns = 1e5) flush to 0, as in float32
            diffuse = diffuse + att * Id * lambert(N, L)[..., None]
            if specular:
                spec = spec + att * Is * specular_term(N, L, V, Ns, model, energy)[..., None]
    return diffuse, spec


def analytic_max(mat, lights, ambient, *, energy=False):
    """An upper bound of any pixel: Ke + Ka Ia + sum att_max (Kd Id + Ks Is), per channel."""
    Ke, Ka, Kd, Ks = (np.asarray(c, np.float64) for c in (mat.Ke, mat.Ka, mat.Kd, mat.Ks))
    bound = Ke + Ka * np.asarray(ambient, np.float64)
    e = energy_factor(mat.Ns) if energy else 1.0
    for lt in lights:
        # kl, kq, d >= 0, so the denominator is at least kc (and never below ATT_MIN_DENOM)
        att_max = 1.0 if lt.type == "directional" else 1.0 / max(lt.attenuation[0], ATT_MIN_DENOM)
        bound = bound + att_max * (Kd * np.asarray(lt.Id) + Ks * np.asarray(lt.Is) * e)
    return bound
