"""Outputs on samples/ and the corpus are those recorded: byte for byte, except the images the GPU
drew, which match their recorded grid of block means within a tolerance (recorded_outputs.py)."""

from __future__ import annotations

import json
import os

import pytest

from recorded_outputs import CORPUS, MANIFEST, grids_match, record


@pytest.fixture(scope="module")
def recorded():
    with open(MANIFEST, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def now():
    return record()


def test_every_recorded_command_gives_the_same_output(recorded, now):
    names = [n for n in recorded if not n.endswith(("-corpus", "-corpus-mtl")) and "-corpus-" not in n]
    if os.path.isdir(CORPUS):
        names = list(recorded)
    missing = [n for n in names if n not in now]
    assert not missing, f"commands no longer run: {missing}"
    differ = {n: {k for k in ("rc", "stdout", "stderr") if now[n][k] != recorded[n][k]} |
              ({"files"} if not _same_files(recorded[n]["files"], now[n]["files"]) else set()) for n in names}
    differ = {n: d for n, d in differ.items() if d}
    detail = {n: {k: (recorded[n][k], now[n][k]) for k in d} for n, d in list(differ.items())[:3]}
    assert not differ, f"outputs changed: {differ}\n{json.dumps(detail, indent=1)[:4000]}"


def _same_files(was: dict, now: dict) -> bool:
    if was.keys() != now.keys():
        return False
    for name, a in was.items():
        b = now[name]
        if isinstance(a, dict) != isinstance(b, dict):
            return False
        if not (grids_match(a["grid"], b["grid"]) if isinstance(a, dict) else a == b):
            return False
    return True


def test_a_moved_or_recoloured_image_does_not_match_its_grid(tmp_path):
    """The tolerance lets a driver's rounding through, not a different picture."""
    import numpy as np

    from mtlstudio.images import write_image
    from recorded_outputs import image_grid

    y, x = np.mgrid[0:64, 0:64] / 63.0
    img = np.stack([x, y, 0.5 * np.ones_like(x), np.ones_like(x)], axis=-1).astype(np.float32)
    variants = {"same": img, "noise": np.clip(img + np.random.default_rng(1).normal(0, 2 / 255, img.shape), 0, 1),
                "shifted": np.roll(img, 6, axis=1), "tinted": img * np.array([1.0, 0.85, 1.0, 1.0], np.float32)}
    grids = {}
    for k, v in variants.items():
        write_image(str(tmp_path / f"{k}.png"), v.astype(np.float32))
        grids[k] = image_grid(str(tmp_path / f"{k}.png"))
    assert grids_match(grids["same"], grids["noise"])
    assert not grids_match(grids["same"], grids["shifted"]) and not grids_match(grids["same"], grids["tinted"])


def test_the_corpus_part_ran_or_is_skipped_with_a_reason(now):
    if not os.path.isdir(CORPUS):
        pytest.skip(f"shared corpus not found at {CORPUS}: only the samples' outputs were compared")
    assert any(n.startswith("convert-corpus") for n in now)
