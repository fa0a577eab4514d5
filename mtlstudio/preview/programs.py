"""GLSL programs from ``shaders/``, one per (program, feature set), cached per GL context.

A shader file is read, its ``#include "x.glsl"`` lines are expanded, and the
feature defines are injected right after ``#version``, each file section
followed by ``#line`` so driver errors point at the real file and line.
"""

from __future__ import annotations

import re

from mtlstudio.preview.scene import MAX_LIGHTS_PER_TYPE
from mtlstudio.resources import shader_text

GLSL_VERSION = "#version 330 core"

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


class ShaderError(RuntimeError):
    pass


def _read(name: str) -> str:
    return shader_text(name)


def expand(name: str, files: list[str] | None = None, _depth: int = 0) -> tuple[str, list[str]]:
    """Source of ``name`` with includes expanded, and the list of files (index = #line source number)."""
    files = [] if files is None else files
    if _depth > 8:
        raise ShaderError(f"{name}: includes nested too deep")
    idx = len(files)
    files.append(name)
    out = [f"#line 1 {idx}"]
    for n, line in enumerate(_read(name).splitlines(), 1):
        m = _INCLUDE.match(line)
        if m:
            sub, _ = expand(m.group(1), files, _depth + 1)
            out.append(sub)
            out.append(f"#line {n + 1} {idx}")
        else:
            out.append(line)
    return "\n".join(out), files


def define_lines(features) -> list[str]:
    out = []
    for f in sorted(features):
        name, _, value = f.partition("=")
        out.append(f"#define {name} {value}".rstrip())
    return out


def source(name: str, features) -> tuple[str, list[str]]:
    body, files = expand(name)
    limits = [f"#define MAX_LIGHTS {MAX_LIGHTS_PER_TYPE}"]  # the uniform arrays' length, for every program
    return "\n".join([GLSL_VERSION] + limits + define_lines(features) + [body]) + "\n", files


def _explain(err: Exception, program: str, features, files_by_stage) -> ShaderError:
    text = str(err)
    first = next((ln for ln in text.splitlines() if "error" in ln.lower()), text.strip().splitlines()[0] if text.strip()
                 else "unknown error")
    m = re.search(r"(\d+):(\d+)\(\d+\)", first)
    where = ""
    if m:
        src, line = int(m.group(1)), int(m.group(2))
        for files in files_by_stage:
            if src < len(files):
                where = f" at {files[src]}:{line}"
                break
    feats = ", ".join(sorted(features)) or "(none)"
    return ShaderError(f"shader program '{program}' with features [{feats}] failed to compile{where}: {first.strip()}")


class ProgramCache:
    """Compiled programs of one GL context, keyed by ``(name, frozenset(features))``."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._programs = {}
        self.compiles = 0  # how many programs were compiled (tests check sliders compile nothing)

    def get(self, name: str, features, *, varyings=None):
        key = (name, frozenset(features))
        prog = self._programs.get(key)
        if prog is None:
            vs, vfiles = source(f"{name}.vert", key[1])
            fs, ffiles = (None, [])
            if varyings is None:
                fs, ffiles = source(f"{name}.frag", key[1])
            try:
                if varyings is None:
                    prog = self.ctx.program(vertex_shader=vs, fragment_shader=fs)
                else:
                    prog = self.ctx.program(vertex_shader=vs, varyings=list(varyings))
            except Exception as e:  # moderngl raises a plain Error with the driver log
                raise _explain(e, name, key[1], [vfiles, ffiles]) from None
            self._programs[key] = prog
            self.compiles += 1
        return prog

    def __len__(self):
        return len(self._programs)

    def release(self):
        for p in self._programs.values():
            p.release()
        self._programs.clear()
