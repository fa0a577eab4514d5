"""Outputs on samples/ and the corpus are byte for byte those recorded before the package moved."""

from __future__ import annotations

import json
import os

import pytest

from recorded_outputs import CORPUS, MANIFEST, record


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
    differ = {n: {k for k in ("rc", "stdout", "stderr", "files") if now[n][k] != recorded[n][k]}
              for n in names}
    differ = {n: d for n, d in differ.items() if d}
    detail = {n: {k: (recorded[n][k], now[n][k]) for k in d} for n, d in list(differ.items())[:3]}
    assert not differ, f"outputs changed: {differ}\n{json.dumps(detail, indent=1)[:4000]}"


def test_the_corpus_part_ran_or_is_skipped_with_a_reason(now):
    if not os.path.isdir(CORPUS):
        pytest.skip(f"shared corpus not found at {CORPUS}: only the samples' outputs were compared")
    assert any(n.startswith("convert-corpus") for n in now)
