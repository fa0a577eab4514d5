"""Float64 twins of ``shaders/usdpreviewsurface.glsl`` (the UsdPreviewSurface BRDF), vectorised
with numpy: each follows the GLSL line by line, clamps included, so that tests run both over the
same tables.  Surface parameters broadcast against the vectors' leading axes."""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.preview.lighting64 import dot, light_ray, safe_normalize

ROUGHNESS_MIN = 0.02
CLEARCOAT_F0 = 0.04
F90_GAIN = 50.0 * 0.33  # F90 = clamp(F90_GAIN (F0.r + F0.g + F0.b), 0, 1): no specular at all where F0 is 0


def schlick(EdotH):
    m = np.clip(1.0 - np.asarray(EdotH, np.float64), 0.0, 1.0)
    return m ** 5


def ggx(roughness, NdotH):
    r = np.clip(np.asarray(roughness, np.float64), ROUGHNESS_MIN, 1.0)
    a2 = r ** 4
    c = np.clip(np.asarray(NdotH, np.float64), 0.0, 1.0)
    s2 = (1.0 - c) * (1.0 + c)
    d = s2 + a2 * c * c
    return a2 / (math.pi * d * d)


def visibility(roughness, NdotL, NdotE):
    r = np.clip(np.asarray(roughness, np.float64), ROUGHNESS_MIN, 1.0)
    k = r * r * 0.5
    l = np.clip(NdotL, 0.0, 1.0) * (1.0 - k) + k
    e = np.clip(NdotE, 0.0, 1.0) * (1.0 - k) + k
    return 1.0 / (4.0 * l * e)


def fresnel_colors(diffuse, specular, metallic, ior, specular_workflow):
    """(F0, F90) of the first lobe; arrays (..., 3)."""
    diffuse = np.asarray(diffuse, np.float64)
    ior = np.asarray(ior, np.float64)[..., None]
    metallic = np.asarray(metallic, np.float64)[..., None]
    R = (1.0 - ior) / (1.0 + ior)
    sw = np.asarray(specular_workflow, bool)[..., None]
    F0 = np.where(sw, np.asarray(specular, np.float64), R * R + (diffuse - R * R) * metallic)
    F90 = np.broadcast_to(np.clip(F90_GAIN * np.sum(F0, axis=-1, keepdims=True), 0.0, 1.0), F0.shape)
    return F0, F90


def light_parts(N, L, E, *, diffuse, specular=(0.0, 0.0, 0.0), metallic=0.0, roughness=0.5, clearcoat=0.0,
                clearcoat_roughness=0.01, ior=1.5, occlusion=1.0, specular_workflow=False):
    """``usd_light_parts``: (diffuse part, specular part) of one light of colour 1, each (..., 3)."""
    N, L, E = (np.asarray(v, np.float64) for v in (N, L, E))
    NdotL = dot(N, L)
    NdotE = np.maximum(dot(N, E), 0.0)
    H = safe_normalize(L + E)
    NdotH = np.maximum(dot(N, H), 0.0)
    EdotH = np.maximum(dot(E, H), 0.0)
    fr = schlick(EdotH)[..., None]
    F0, F90 = fresnel_colors(diffuse, specular, metallic, ior, specular_workflow)
    F = F0 + (F90 - F0) * fr
    sw = np.asarray(specular_workflow, bool)[..., None]
    keep = np.where(sw, 1.0, 1.0 - np.asarray(metallic, np.float64)[..., None])
    d = np.asarray(diffuse, np.float64) * keep * (1.0 - F)
    spec = F * (ggx(roughness, NdotH) * visibility(roughness, NdotL, NdotE) * math.pi)[..., None]
    cc = np.asarray(clearcoat, np.float64)
    Fc = CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * fr[..., 0]
    spec = spec + np.where(cc > 0.0, cc * Fc * ggx(clearcoat_roughness, NdotH)
                           * visibility(clearcoat_roughness, NdotL, NdotE) * math.pi, 0.0)[..., None]
    lit = (NdotL > 0.0)[..., None]
    w = np.asarray(occlusion, np.float64)[..., None] * NdotL[..., None]
    return np.where(lit, w * d, 0.0), np.where(lit, w * spec, 0.0)


def light(N, L, E, **surface):
    """``usd_light``: what one light of colour 1 along L gives toward E, (..., 3)."""
    d, s = light_parts(N, L, E, **surface)
    return d + s


def accumulate(P, N, E, lights, **surface):
    """``(diffuse, specular)`` sums over the scene's lights (``accumulate_lights`` in lights.glsl
    with usdsurface.frag's add_light), each (..., 3)."""
    shape = np.broadcast_shapes(np.shape(P), np.shape(N))
    diffuse, spec = np.zeros(shape), np.zeros(shape)
    for lt in lights:
        L, att = light_ray(P, lt, shape)
        d, s = light_parts(N, L, E, **surface)
        diffuse = diffuse + att * np.asarray(lt.Id, np.float64) * d
        spec = spec + att * np.asarray(lt.Is, np.float64) * s
    return diffuse, spec


def shade(P, N, E, lights, ambient, *, emissive, diffuse, metallic, occlusion, specular_workflow, **surface):
    """usdsurface.frag's colour before alpha, (..., 3): emissiveColor + Ia diffuseColor
    (1 - metallic) occlusion + the lights' diffuse and specular sums (``accumulate``)."""
    d, s = accumulate(P, N, E, lights, diffuse=diffuse, metallic=metallic, occlusion=occlusion,
                      specular_workflow=specular_workflow, **surface)
    keep = np.where(np.asarray(specular_workflow, bool), 1.0, 1.0 - np.asarray(metallic, np.float64))[..., None]
    occ = np.asarray(occlusion, np.float64)[..., None]
    return np.asarray(emissive, np.float64) + np.asarray(ambient, np.float64) * diffuse * keep * occ + d + s
