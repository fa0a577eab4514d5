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


def run_table(program: str, fields, outs, table: dict) -> dict:
    """Run a test vertex shader over a table of inputs, one vertex per row, and return its outputs
    through transform feedback: ``fields`` and ``outs`` are ``[(name, width)]``; float64 results."""
    import numpy as np

    r = gpu()
    with r.ctx:  # make the renderer's context current
        prog = r.programs.get(program, frozenset(), varyings=[n for n, _ in outs])
        n = len(table[fields[0][0]])
        data = np.hstack([np.asarray(table[name], np.float32).reshape(n, k) for name, k in fields])
        vbo = r.ctx.buffer(np.ascontiguousarray(data, np.float32).tobytes())
        vao = r.ctx.vertex_array(prog, [(vbo, " ".join(f"{k}f" for _, k in fields), *[f for f, _ in fields])],
                                 skip_errors=True)
        width = sum(k for _, k in outs)
        out = r.ctx.buffer(reserve=n * width * 4)
        fbo = r.ctx.simple_framebuffer((1, 1))  # a surfaceless EGL context has no default framebuffer
        fbo.use()
        vao.transform(out, vertices=n)
        fbo.release()
        res = np.frombuffer(out.read(), np.float32).reshape(n, width).astype(np.float64)
        for o in (vao, vbo, out):
            o.release()
    result, i = {}, 0
    for name, k in outs:
        result[name] = res[:, i:i + k] if k > 1 else res[:, i]
        i += k
    return result
