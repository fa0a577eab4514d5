"""The appearance measure (issue 22): the exported USD looks like the Blinn-Phong preview the
artist tuned.  Mean CIE76 difference of the two 96 x 96 previews under the studio rig with no
environment and no ambient light, over every non-PBR material of samples/ and the shared corpus:
median <= 3 and 95th percentile <= 10 (benchmarks/bench_appearance.py prints the whole report)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from gl_helpers import gpu
from helpers import CORPUS, SAMPLES
from mtlstudio.preview.appearance import delta_e, image_delta_e, percentile
from mtlstudio.usd.appearance import materials, measure


def test_delta_e_of_known_colours():
    assert delta_e(np.array([0.5, 0.5, 0.5]), np.array([0.5, 0.5, 0.5])) == 0.0
    # white against black is L* 100
    assert delta_e(np.array([1.0, 1.0, 1.0]), np.array([0.0, 0.0, 0.0])) == pytest.approx(100.0, abs=1e-6)
    a = np.zeros((4, 4, 4))
    b = np.zeros((4, 4, 4))
    a[1:3, 1:3] = (1.0, 1.0, 1.0, 1.0)
    b[1:, 1:] = (0.0, 0.0, 0.0, 1.0)
    assert image_delta_e(a, b) == pytest.approx(100.0, abs=1e-6)  # (over the 4 pixels both cover)


def test_the_export_looks_like_the_blinn_phong_preview():
    gpu()
    corpus = os.path.isdir(CORPUS)  # (without it, a fresh clone: the samples alone)
    mats, _ = materials([SAMPLES] + ([CORPUS] if corpus else []))
    assert len(mats) >= (20 if corpus else 10)
    fitted = [r[0] for r in measure(mats, None)]
    literal = [r[0] for r in measure(mats, None, "literal")]
    med, p95 = percentile(fitted, 50), percentile(fitted, 95)
    assert np.nansum(literal) > np.nansum(fitted)  # the fit is what makes it: specularColor = Ks does worse
    if not corpus:  # (the goal is over the samples and the corpus: of 11 samples, illum 0's 18 is the 95th)
        assert med <= 3.0, med
        pytest.skip(f"shared corpus not found at {CORPUS}: only the samples' median was checked ({med:.2f})")
    assert med <= 3.0 and p95 <= 10.0, (med, p95)
    assert percentile(literal, 95) > p95
