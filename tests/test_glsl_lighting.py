"""The GLSL lighting functions, run on the GPU (llvmpipe in CI) over tables of inputs,
against their float64 twins in mtlstudio/preview/lighting64.py -- hard cases included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from gl_helpers import run_table
from mtlstudio.preview import lighting64 as lg

FIELDS = [("in_N", 3), ("in_L", 3), ("in_V", 3), ("in_Ns", 1), ("in_att", 3), ("in_d", 1), ("in_D", 3),
          ("in_cone", 2), ("in_x", 1)]
OUTS = [("out_normalized", 3), ("out_lambert", 1), ("out_blinn", 1), ("out_phong", 1), ("out_pow", 1),
        ("out_att", 1), ("out_spot", 1), ("out_energy", 1)]


def run_gpu(table: dict) -> dict:
    return run_table("lighting_test", FIELDS, OUTS, table)


def run_cpu(t: dict) -> dict:
    N, L, V, Ns = (np.asarray(t[k], np.float64) for k in ("in_N", "in_L", "in_V", "in_Ns"))
    return {
        "out_normalized": lg.safe_normalize(N),
        "out_lambert": lg.lambert(N, L),
        "out_blinn": lg.blinn_phong_spec(N, L, V, Ns),
        "out_phong": lg.phong_spec(N, L, V, Ns),
        "out_pow": lg.spec_pow(np.asarray(t["in_x"]), Ns),
        "out_att": lg.attenuation(np.asarray(t["in_att"]), np.asarray(t["in_d"])),
        "out_spot": np.array([lg.spot_factor(L[i], np.asarray(t["in_D"][i]), t["in_cone"][i][0], t["in_cone"][i][1])
                              for i in range(len(N))], np.float64).reshape(-1),
        "out_energy": lg.energy_factor(Ns),
    }


def unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v)


# name -> one row of inputs: the hard cases of issue 3 and ordinary ones
ROWS = {
    "ordinary": dict(N=unit([0, 0, 1]), L=unit([1, 1, 1]), V=unit([0, 0.2, 1]), Ns=32),
    "Ns=0 (pow(0,0))": dict(N=unit([0, 0, 1]), L=unit([1, 0, 1]), V=unit([-1, 0, 1]), Ns=0, x=0.0),
    "Ns=1e5": dict(N=unit([0, 0, 1]), L=unit([0.01, 0, 1]), V=unit([-0.01, 0, 1]), Ns=1e5, x=0.99999),
    "light behind": dict(N=unit([0, 0, 1]), L=unit([0, 0.3, -1]), V=unit([0, 0.3, 1]), Ns=10),
    "L = -V (zero half vector)": dict(N=unit([0, 0, 1]), L=unit([0.3, 0, 1]), V=-unit([0.3, 0, 1]), Ns=50),
    "grazing light": dict(N=unit([0, 0, 1]), L=unit([1, 0, 1e-7]), V=unit([0, 0, 1]), Ns=8),
    "grazing view": dict(N=unit([0, 0, 1]), L=unit([0, 0, 1]), V=unit([1, 0, 1e-7]), Ns=8),
    "zero normal": dict(N=[0.0, 0.0, 0.0], L=unit([0, 0, 1]), V=unit([0, 0, 1]), Ns=20),
    "tiny normal": dict(N=[1e-20, 0.0, 0.0], L=unit([1, 0, 0]), V=unit([1, 0, 0]), Ns=20),
    "light on surface kc=0": dict(att=[0.0, 1.0, 1.0], d=0.0, L=[0.0, 0.0, 0.0]),
    "att zero everything": dict(att=[0.0, 0.0, 0.0], d=5.0),
    "att quadratic": dict(att=[1.0, 0.1, 0.05], d=3.0),
    "spot inside": dict(L=unit([0, 0, 1]), D=unit([0, 0, -1]), cone=[math.cos(0.2), math.cos(0.4)]),
    "spot edge": dict(L=unit([math.sin(0.3), 0, math.cos(0.3)]), D=unit([0, 0, -1]),
                      cone=[math.cos(0.2), math.cos(0.4)]),
    "spot zero width": dict(L=unit([0, 0, 1]), D=unit([0, 0, -1]), cone=[math.cos(0.3), math.cos(0.3)]),
    "spot outside": dict(L=unit([1, 0, 0.1]), D=unit([0, 0, -1]), cone=[math.cos(0.2), math.cos(0.4)]),
    "pow negative x": dict(x=-0.5, Ns=3.0),
    "pow x>1": dict(x=1.5, Ns=3.0),
}
DEFAULTS = dict(N=unit([0, 0, 1]), L=unit([0, 0, 1]), V=unit([0, 0, 1]), Ns=10.0, att=[1.0, 0.0, 0.0], d=1.0,
                D=unit([0, 0, -1]), cone=[math.cos(0.2), math.cos(0.4)], x=0.5)


def table(rows):
    t = {f"in_{k}": [] for k in DEFAULTS}
    for row in rows:
        full = {**DEFAULTS, **row}
        for k, v in full.items():
            t[f"in_{k}"].append(np.atleast_1d(np.asarray(v, np.float64)))
    # the GPU reads float32: give the float64 twin the same (rounded) inputs
    out = {k: np.array(v).astype(np.float32).astype(np.float64) for k, v in t.items()}
    return {k: (v[:, 0] if v.shape[1] == 1 else v) for k, v in out.items()}


# float32 on the GPU against float64: tolerance relative to the size of the value.  x^Ns turns
# the float32 rounding of its argument (~1.2e-7) into an error of about Ns * 1.2e-7.
TOL = {"out_normalized": 1e-6, "out_lambert": 1e-6, "out_blinn": 2e-4, "out_phong": 2e-4, "out_pow": 2e-4,
       "out_att": 1e-5, "out_spot": 1e-5, "out_energy": 1e-6}
POW_AMPLIFIED = ("out_blinn", "out_phong", "out_pow")


def compare(gpu_out, cpu_out, names, Ns):
    for key, tol in TOL.items():
        g, c = np.asarray(gpu_out[key]), np.asarray(cpu_out[key])
        assert np.isfinite(g).all(), (key, names)
        err = np.abs(g - c) / np.maximum(1.0, np.abs(c))
        limit = tol + (2.4e-7 * np.asarray(Ns) if key in POW_AMPLIFIED else 0.0)
        bad = np.nonzero(err.reshape(len(names), -1).max(axis=1) > limit)[0]
        assert len(bad) == 0, {names[i]: (key, g[i], c[i]) for i in bad}


def test_functions_match_float64_on_the_table():
    names = list(ROWS)
    t = table(ROWS.values())
    compare(run_gpu(t), run_cpu(t), names, t["in_Ns"])


@pytest.mark.parametrize("name, key, expected", [
    ("Ns=0 (pow(0,0))", "out_pow", 1.0),
    ("Ns=0 (pow(0,0))", "out_blinn", 1.0),
    ("light behind", "out_blinn", 0.0),
    ("light behind", "out_phong", 0.0),
    ("light behind", "out_lambert", 0.0),
    ("L = -V (zero half vector)", "out_blinn", 0.0),
    ("zero normal", "out_lambert", 0.0),
    ("zero normal", "out_blinn", 0.0),
    ("light on surface kc=0", "out_att", 1e4),
    ("spot inside", "out_spot", 1.0),
    ("spot outside", "out_spot", 0.0),
    ("pow negative x", "out_pow", 0.0),
])
def test_guards_give_the_defined_value(name, key, expected):
    t = table([ROWS[name]])
    for out in (run_gpu(t), run_cpu(t)):
        assert float(np.asarray(out[key]).reshape(-1)[0]) == pytest.approx(expected, rel=1e-5, abs=1e-6)


def test_zero_normal_normalizes_to_zero_not_nan():
    t = table([ROWS["zero normal"], ROWS["tiny normal"]])
    for out in (run_gpu(t), run_cpu(t)):
        assert np.isfinite(out["out_normalized"]).all()
        assert np.all(out["out_normalized"][0] == 0)


vec3 = hs.tuples(*[hs.floats(-1e3, 1e3, allow_nan=False, width=32)] * 3)


@settings(max_examples=25, deadline=None)
@given(hs.lists(hs.fixed_dictionaries({
    "N": vec3, "L": vec3, "V": vec3, "Ns": hs.floats(0, 1e5, width=32),
    "att": hs.tuples(*[hs.floats(0, 10, width=32)] * 3), "d": hs.floats(0, 1e3, width=32),
    "x": hs.floats(-2, 2, width=32)}), min_size=1, max_size=64))
def test_property_finite_nonnegative_bounded(rows):
    rows = [{**r, "L": lg.safe_normalize(np.asarray(r["L"])), "V": lg.safe_normalize(np.asarray(r["V"])),
             "N": lg.safe_normalize(np.asarray(r["N"]))} for r in rows]
    t = table(rows)
    for out in (run_gpu(t), run_cpu(t)):
        for key in ("out_lambert", "out_blinn", "out_phong", "out_pow", "out_spot"):
            v = out[key]
            assert np.isfinite(v).all() and (v >= 0).all() and (v <= 1 + 1e-5).all(), key
        assert np.isfinite(out["out_att"]).all() and (out["out_att"] > 0).all()
        assert (out["out_att"] <= 1.0 / lg.ATT_MIN_DENOM * (1 + 1e-5)).all()
