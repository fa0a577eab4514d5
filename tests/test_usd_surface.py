"""The UsdPreviewSurface BRDF (shaders/usdpreviewsurface.glsl) on the GPU (llvmpipe in CI) over
tables of inputs, against its float64 twin (mtlstudio/preview/surface64.py), hard cases included:
no NaN, no Inf, ever; and the energy the specular lobe returns."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from gl_helpers import run_table
from mtlstudio.preview import surface64 as s64

FIELDS = [("in_N", 3), ("in_L", 3), ("in_E", 3), ("in_diffuse", 3), ("in_specular", 3), ("in_params", 4),
          ("in_more", 3)]
OUTS = [("out_light", 3), ("out_ggx", 1), ("out_vis", 1), ("out_schlick", 1)]


def run_gpu(table: dict) -> dict:
    return run_table("usd_surface_test", FIELDS, OUTS, table)


def run_cpu(t: dict) -> dict:
    N, L, E = (np.asarray(t[k], np.float64) for k in ("in_N", "in_L", "in_E"))
    p, m = np.asarray(t["in_params"], np.float64), np.asarray(t["in_more"], np.float64)
    H = s64.safe_normalize(L + E)
    return {
        "out_light": s64.light(N, L, E, diffuse=t["in_diffuse"], specular=t["in_specular"], metallic=p[:, 0],
                               roughness=p[:, 1], clearcoat=p[:, 2], clearcoat_roughness=p[:, 3], ior=m[:, 0],
                               occlusion=m[:, 1], specular_workflow=m[:, 2] > 0.5),
        "out_ggx": s64.ggx(p[:, 1], np.maximum(np.sum(N * H, -1), 0.0)),
        "out_vis": s64.visibility(p[:, 1], np.sum(N * L, -1), np.sum(N * E, -1)),
        "out_schlick": s64.schlick(np.maximum(np.sum(E * H, -1), 0.0)),
    }


def unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v)


def table(rows) -> dict:
    keys = [f for f, _ in FIELDS]
    return {k: np.asarray([r[i] for r in rows], np.float64) for i, k in enumerate(keys)}


def _row(N=(0, 0, 1), L=(0, 0, 1), E=(0, 0, 1), diffuse=(0.5, 0.5, 0.5), specular=(0.04, 0.04, 0.04),
         metallic=0.0, roughness=0.5, clearcoat=0.0, cc_rough=0.1, ior=1.5, occlusion=1.0, sw=0.0):
    return (unit(N), unit(L), unit(E), diffuse, specular, (metallic, roughness, clearcoat, cc_rough),
            (ior, occlusion, sw))


GRAZE = (1.0, 0.0, 1e-4)
HARD = [
    _row(),
    _row(roughness=0.0), _row(roughness=1.0), _row(roughness=0.0, metallic=1.0), _row(metallic=1.0),
    _row(ior=1.0), _row(ior=1e6), _row(ior=1e-6),  # F0 = 0; F0 -> 1
    _row(E=GRAZE), _row(L=GRAZE), _row(L=GRAZE, E=(-1.0, 0.0, 1e-4)), _row(L=(0, 0, -1)),  # N.E -> 0, N.L -> 0, behind
    _row(L=(1, 0, 0.0001), E=(-1, 0, 0.0001), roughness=0.0),  # L ~ -E: H undefined
    _row(diffuse=(50.0, 20.0, 0.0), specular=(5.0, 5.0, 5.0), sw=1.0),  # HDR
    _row(clearcoat=1.0, cc_rough=0.0), _row(clearcoat=1.0, cc_rough=1.0, E=GRAZE),
    _row(specular=(0.0, 0.0, 0.0), roughness=1.0, sw=1.0), _row(occlusion=0.0),
    _row(L=(0.3, 0.2, 1.0), E=(-0.2, 0.1, 1.0), roughness=0.3, metallic=0.5, clearcoat=0.5),
]


def compare(gpu_out, cpu_out, exact=None, rtol=2e-5):
    """Equal within float32 precision (``exact``: the rows to hold to it; the others, whose half
    vector comes from nearly opposite L and E and so is ill-conditioned, need only be finite)."""
    for name in gpu_out:
        g, c = gpu_out[name], cpu_out[name]
        assert np.all(np.isfinite(g)) and np.all(np.isfinite(c)), name
        tol = rtol * np.maximum(1.0, np.abs(c)) + 1e-6  # float32 against float64, relative where large
        bad = np.abs(g - c) > tol
        if exact is not None:
            bad &= exact if bad.ndim == 1 else exact[:, None]
        assert not bad.any(), (name, np.argwhere(bad)[:5].tolist(), g[bad][:5], c[bad][:5])


def test_the_glsl_matches_its_float64_twin_on_the_hard_cases():
    t = table(HARD)
    compare(run_gpu(t), run_cpu(t))


def test_light_units_a_white_light_on_a_lambertian_surface_gives_its_diffuse_colour():
    """specularColor 0, roughness 1, light and eye along the normal: exactly diffuseColor (as Kd Id N.L)."""
    t = table([_row(diffuse=(0.5, 0.25, 1.0), specular=(0.0, 0.0, 0.0), roughness=1.0, sw=1.0)])
    for out in (run_gpu(t), run_cpu(t)):
        assert np.allclose(out["out_light"][0], (0.5, 0.25, 1.0), atol=1e-6)


@pytest.mark.parametrize("roughness", [0.2, 0.35, 0.5, 0.75, 1.0])
@pytest.mark.parametrize("theta_deg", [0.0, 45.0, 75.0])
def test_white_furnace_the_specular_lobe_never_returns_more_than_it_receives(roughness, theta_deg):
    """specularColor 1 (F0 = F90 = 1: F is 1 everywhere, no diffuse left): the lobe's albedo,
    integrated over the hemisphere of lights, is at most 1, and loses at most what single
    scattering loses."""
    th = math.radians(theta_deg)
    E = np.array([math.sin(th), 0.0, math.cos(th)])
    # quadrature over the hemisphere of light directions, finer around the mirror direction
    n_t, n_p = 720, 360
    u = (np.arange(n_t) + 0.5) / n_t
    tl = u ** 2 * (math.pi / 2)  # (denser near the normal)
    pl = (np.arange(n_p) + 0.5) / n_p * 2 * math.pi
    T, P = np.meshgrid(tl, pl, indexing="ij")
    L = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    dw = (np.sin(T) * (2 * u * math.pi / 2 / n_t)[:, None] * (2 * math.pi / n_p))
    N = np.broadcast_to([0.0, 0.0, 1.0], L.shape)
    out = s64.light(N, L, np.broadcast_to(E, L.shape), diffuse=(1.0, 1.0, 1.0), specular=(1.0, 1.0, 1.0),
                    roughness=roughness, specular_workflow=True)
    albedo = float(np.sum(out[..., 0] * dw)) / math.pi  # (light units: every term is times pi)
    assert np.isfinite(albedo)
    assert albedo <= 1.0 + 2e-3, albedo
    # single scattering loses energy as roughness grows (no multiple bounces between microfacets):
    # with Storm's geometry term (k = alpha / 2) about 70 % at roughness 1 seen from above, less
    # elsewhere; never all of it
    assert albedo >= (0.85 if roughness <= 0.2 else 0.25), albedo


@settings(max_examples=150, deadline=None, derandomize=True)
@given(hs.lists(hs.tuples(*[hs.floats(-1, 1, allow_nan=False)] * 9, hs.floats(0, 1), hs.floats(0, 1),
                          hs.floats(0, 1), hs.floats(1.0, 3.0), hs.booleans()), min_size=1, max_size=24))
def test_property_finite_nonnegative_and_equal_to_the_twin(rows):
    built = []
    for r in rows:
        vecs = [np.asarray(r[i:i + 3]) for i in (0, 3, 6)]
        vecs = [v if np.linalg.norm(v) > 1e-3 else np.array([0.0, 0.0, 1.0]) for v in vecs]
        built.append(_row(*vecs, metallic=r[9], roughness=r[10], clearcoat=r[11], ior=r[12], sw=float(r[13])))
    t = table(built)
    g, c = run_gpu(t), run_cpu(t)
    assert np.all(g["out_light"] >= 0.0) and np.all(c["out_light"] >= 0.0)
    # (a sharp GGX peak amplifies float32's rounding of N.H: 1e-4 from the peak, D's relative
    # sensitivity is about 1e4, so random rows are held to 2e-3; the hard-case table to 2e-5)
    compare(g, c, exact=np.linalg.norm(t["in_L"] + t["in_E"], axis=1) > 0.2, rtol=2e-3)
