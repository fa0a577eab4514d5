"""The accuracy report: relations that must hold, not numbers."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from gl_helpers import gpu
from mtlstudio.preview import accuracy
from mtlstudio.cli import main
from mtlstudio.preview.scene import Camera, Scene


@pytest.fixture(scope="module")
def rows():
    gpu()
    rows, _ = accuracy.run(96, quick=True, ss=8, frames=1, knobs=("shading", "tessellation", "msaa"))
    return rows


def by(rows, knob):
    return [r for r in rows if r.knob == knob]


def test_flat_worse_than_gouraud_worse_than_phong(rows):
    flat, gouraud, phong = (r.rmse_interior for r in by(rows, "shading"))
    assert flat > gouraud > phong


def test_finer_tessellation_never_raises_the_error_beyond_noise(rows):
    errs = [r.rmse_interior for r in by(rows, "tessellation")]
    for coarse, fine in zip(errs, errs[1:]):
        assert fine <= coarse * 1.05 + 1e-4
    assert errs[-1] < errs[0] / 5


def test_more_msaa_samples_lower_the_silhouette_error(rows):
    errs = [r.rmse_silhouette for r in by(rows, "msaa")]
    for fewer, more in zip(errs, errs[1:]):
        assert more <= fewer + 1e-6
    assert errs[-1] < errs[0] / 2


def test_ground_truth_is_exact_where_smooth():
    scene = Scene(accuracy.LIGHTS, accuracy.AMBIENT, Camera())
    a = accuracy.ground_truth(accuracy.GLOSSY, scene, 32, 8)
    b = accuracy.ground_truth(accuracy.GLOSSY, scene, 32, 16)
    inner = (a[..., 3] == 1) & (b[..., 3] == 1)
    assert np.abs(a - b)[inner].max() < 0.02  # supersampling has converged inside
    assert 0 < a[..., 3].mean() < 1


def test_pareto_front():
    R = accuracy.Row
    rows = [R("k", "a", 1, 0.5, 0, 0), R("k", "b", 2, 0.6, 0, 0), R("k", "c", 3, 0.1, 0, 0)]
    assert [r.setting for r in accuracy.pareto(rows)] == ["a", "c"]


def test_cli_report(tmp_path):
    gpu()
    out = tmp_path / "acc"
    assert main(["bench", "accuracy", "--out", str(out), "--quick", "--size", "48"]) == 0
    with open(out / "accuracy.csv", newline="") as f:
        table = list(csv.reader(f))
    assert table[0][:6] == ["knob", "setting", "ms_per_frame", "rmse", "max_err", "psnr_db"]
    knobs = [r[0] for r in table[1:]]
    assert list(dict.fromkeys(knobs)) == ["shading", "tessellation", "msaa", "precision", "specular", "filtering",
                                          "usd tessellation", "usd precision", "env samples", "env levels",
                                          "env map size", "env irradiance", "env lut"]
    assert [r[1] for r in table[1:] if r[0] == "shading"] == ["flat", "gouraud", "phong"]
    for r in table[1:]:
        assert float(r[2]) > 0 and float(r[3]) >= 0
    assert (out / "accuracy.md").read_text().startswith("# Accuracy")
    for png in ("error_vs_time.png", "error_crops.png"):
        assert (out / png).stat().st_size > 1000


def test_cli_refuses_too_few_samples(tmp_path):
    assert main(["bench", "accuracy", "--out", str(tmp_path), "--samples", "4"]) == 2


def test_the_usd_preview_knobs_against_the_ground_truth_of_its_brdf():
    gpu()
    rows, truths = accuracy.run(96, quick=True, ss=8, frames=1, knobs=("usd tessellation", "usd precision"))
    errs = [r.rmse_interior for r in by(rows, "usd tessellation")]
    for coarse, fine in zip(errs, errs[1:]):
        assert fine <= coarse * 1.05 + 1e-4
    assert errs[-1] < errs[0] / 5
    highp, ref = (r for r in by(rows, "usd precision") if "mediump" not in r.setting)
    assert abs(highp.rmse - ref.rmse) < 2e-3  # float32 is as close to the truth as float64 (rasterisation aside)
    assert np.all(np.isfinite(truths["usd"]))


def test_environment_knobs_against_the_monte_carlo_truth():
    """More prefilter samples, levels and irradiance texels never cost accuracy much and the
    coarsest settings are measurably worse; every error finite."""
    from mtlstudio.preview.accuracy_env import KNOBS

    gpu()
    rows, truths = accuracy.run(48, quick=True, ss=8, frames=1, knobs=tuple(KNOBS))
    by = {}
    for r in rows:
        by.setdefault(r.knob, []).append(r)
        assert math.isfinite(r.rmse) and r.rmse < 0.1, (r.knob, r.setting, r.rmse)
    assert set(by) == set(KNOBS)
    assert by["env levels"][0].rmse > 1.2 * by["env levels"][3].rmse  # 3 levels against the default 6
    assert by["env irradiance"][0].rmse > 2 * by["env irradiance"][2].rmse  # 8 texels wide against 32
    assert by["env samples"][-1].rmse <= by["env samples"][0].rmse * 1.05
