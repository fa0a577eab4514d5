"""Golden-image comparison, as the thumbnail tests use it.

Metric (documented in docs/thumbnails.md): both images are 8-bit RGBA of the same size; they
match when the mean absolute difference over all channels is at most 0.5 / 255 and at most 0.2 %
of the pixels differ by more than 16 / 255 in any channel.  A missing baseline is written from
the render and the test fails; ``pytest --update-golden`` (or MTLSTUDIO_UPDATE_GOLDEN=1) rewrites
the baselines.
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import OpenImageIO as oiio
import pytest

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "golden")
MEAN_TOL = 0.5 / 255
PIXEL_TOL = 16 / 255
SHARE_TOL = 0.002


def read8(path: str) -> np.ndarray:
    buf = oiio.ImageBuf(path)
    px = np.asarray(buf.get_pixels(oiio.FLOAT))
    if px.shape[-1] == 3:
        px = np.concatenate([px, np.ones(px.shape[:2] + (1,), px.dtype)], axis=-1)
    return px


def compare(render: str, name: str, update: bool) -> None:
    baseline = os.path.join(GOLDEN, name)
    if update or not os.path.exists(baseline):
        os.makedirs(GOLDEN, exist_ok=True)
        shutil.copyfile(render, baseline)
        if not update:
            pytest.fail(f"no baseline for {name}: wrote {baseline} from this render; check it and commit it")
        return
    a, b = read8(render), read8(baseline)
    assert a.shape == b.shape, f"{name}: size {a.shape} != baseline {b.shape}"
    diff = np.abs(a - b)
    mean = float(diff.mean())
    share = float((diff.max(axis=-1) > PIXEL_TOL).mean())
    assert mean <= MEAN_TOL and share <= SHARE_TOL, (
        f"{name}: mean difference {mean * 255:.2f}/255 (max {MEAN_TOL * 255:.1f}), {share:.2%} of pixels "
        f"off by more than {PIXEL_TOL * 255:.0f}/255 (max {SHARE_TOL:.1%}); run pytest --update-golden if the "
        "change is intended")
