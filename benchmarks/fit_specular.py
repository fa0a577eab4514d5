"""Fit the MTL -> UsdPreviewSurface specular mapping by measurement (issue 22).

For a grid of (Ks, Ns, Kd) the Blinn-Phong preview and the UsdPreviewSurface preview of the
exported material are shaded in float64 (``lighting64``, ``surface64``: the two float64 twins of the
GPU programs) at the pixels of a 64 x 64 material thumbnail under the studio rig, and the mean
CIE76 difference of the two pictures (``preview/appearance.py``) is minimised over the mapping's
parameters:

    specularColor = min(1, K x Ks x roughness^E),   roughness = (2 / (Ns + 2))^(1/4) (as exported)

(the Beckmann-equivalent width of a Phong lobe is alpha^2 = roughness^4 = 2 / (Ns + 2); a GGX lobe
of that width peaks 1 / (pi alpha^2) times higher than Blinn-Phong's, hence an F0 that falls as the
lobe narrows).  Written in the roughness, the formula holds for every --roughness mode.  The
roughness exponent itself was searched too (0.20 to 0.35): 0.3125 gains 0.04 on the mean, not worth
a mapping that no longer inverts to the Ns people know.  The search is a coarse grid, then a finer
one around the best point.  Run::

    python benchmarks/fit_specular.py

It prints the fitted constants (``usd/mapping.py`` holds them), the error of the fit and of the
literal mapping (specularColor = Ks) over the grid, and the worst cases.
"""

from __future__ import annotations

import itertools
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.preview import lighting64 as lg  # noqa: E402
from mtlstudio.preview import surface64 as s64  # noqa: E402
from mtlstudio.preview.appearance import delta_e, sphere_samples  # noqa: E402
from mtlstudio.preview.scene import DEFAULT_LIGHTS  # noqa: E402

KS = (0.04, 0.1, 0.25, 0.5, 0.8, 1.0)
NS = (1.0, 3.0, 10.0, 30.0, 96.0, 250.0, 900.0)
KD = (0.05, 0.3, 0.8)
SIZE = 64


def shading_points():
    return sphere_samples(SIZE)


def blinn_phong(P, N, V, ks, ns, kd):
    diffuse, spec = lg.accumulate_lights(P, N, V, ns, DEFAULT_LIGHTS)
    return kd * diffuse + ks * spec


def usd(P, N, V, f0, rough, kd):
    n = len(P)
    return s64.shade(P, N, V, DEFAULT_LIGHTS, (0.0, 0.0, 0.0), emissive=np.zeros((n, 3)),
                     diffuse=np.full((n, 3), kd), specular=np.full((n, 3), f0), metallic=np.zeros(n),
                     roughness=np.full(n, rough), clearcoat=np.zeros(n), clearcoat_roughness=np.zeros(n),
                     ior=np.full(n, 1.5), occlusion=np.ones(n), specular_workflow=np.ones(n, bool))


def errors(points, mapping) -> dict:
    """(Ks, Ns, Kd) -> mean CIE76 difference under ``mapping(ks, ns) -> (specularColor, roughness)``."""
    P, N, V = points
    out = {}
    for ks, ns, kd in itertools.product(KS, NS, KD):
        f0, rough = mapping(ks, ns)
        out[ks, ns, kd] = float(delta_e(blinn_phong(P, N, V, ks, ns, kd), usd(P, N, V, f0, rough, kd)).mean())
    return out


def fitted(k, e):
    def mapping(ks, ns):
        r = (2.0 / (ns + 2.0)) ** 0.25
        return min(1.0, k * ks * r ** e), r
    return mapping


def literal(ks, ns):
    return ks, (2.0 / (ns + 2.0)) ** 0.25


def search(points, ks, es):
    best = None
    for k, e in itertools.product(ks, es):
        score = float(np.mean(list(errors(points, fitted(k, e)).values())))
        if best is None or score < best[0]:
            best = (score, k, e)
    return best


def main():
    from mtlstudio.usd.mapping import SPECULAR_EXPONENT, SPECULAR_GAIN

    points = shading_points()
    _, k, e = search(points, np.geomspace(0.5, 8.0, 9), (3.0, 4.0, 5.0, 6.0))
    _, k, e = search(points, np.geomspace(k / 1.4, k * 1.4, 7), np.linspace(e - 0.5, e + 0.5, 5))
    fit = errors(points, fitted(k, e))
    lit = errors(points, literal)
    used = errors(points, fitted(SPECULAR_GAIN, SPECULAR_EXPONENT))
    print(f"fitted: specularColor = min(1, {k:.3f} Ks roughness^{e:.3f}); usd/mapping.py has "
          f"{SPECULAR_GAIN:g} Ks roughness^{SPECULAR_EXPONENT:g}")
    for name, errs in (("fitted", fit), ("usd/mapping.py", used), ("literal (specularColor = Ks)", lit)):
        v = np.array(list(errs.values()))
        print(f"{name:30s} mean dE {v.mean():6.2f}  median {np.median(v):6.2f}  95th {np.percentile(v, 95):6.2f}  "
              f"max {v.max():6.2f}  over {len(v)} (Ks, Ns, Kd)")
    print("worst under the fit:")
    for key, v in sorted(fit.items(), key=lambda kv: -kv[1])[:6]:
        print(f"  Ks {key[0]:<5g} Ns {key[1]:<6g} Kd {key[2]:<5g} dE {v:6.2f} (literal {lit[key]:6.2f})")


if __name__ == "__main__":
    main()
