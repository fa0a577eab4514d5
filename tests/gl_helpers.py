"""A shared headless GL renderer for the tests, or a skip with the reason."""

from __future__ import annotations

import functools

import pytest


@functools.lru_cache(maxsize=1)
def _renderer():
    from mtlstudio.preview import shared_gpu_renderer

    try:
        return shared_gpu_renderer(), None
    except Exception as e:  # no EGL / no GL 3.3 on this machine
        return None, str(e)


def gpu():
    r, why = _renderer()
    if r is None:
        pytest.skip(f"no OpenGL 3.3 context (EGL) here: {why}")
    return r
