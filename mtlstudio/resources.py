"""Run-time data that ships inside the package: the GLSL of ``shaders/`` and the sample library of
``samples/``, found with ``importlib.resources`` so that an installed wheel works anywhere."""

from __future__ import annotations

from importlib import resources


def shader_text(name: str) -> str:
    """The text of one GLSL file of ``mtlstudio/shaders``."""
    return resources.files("mtlstudio").joinpath("shaders", name).read_text(encoding="utf-8")


def sample_path(*parts: str) -> str:
    """The path of a bundled sample file (``sample_path("studio.mtl")``), or of the folder."""
    return str(resources.files("mtlstudio").joinpath("samples", *parts))
