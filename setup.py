"""Build of the optional native OBJ scanner; everything else is in pyproject.toml.

The extension is optional: without a C compiler the package installs and works, and OBJ files
are read by the numpy path instead (slower; ``mtlstudio.obj.NATIVE`` says which is in use).
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("mtlstudio._objscan", ["mtlstudio/_objscan.c"], optional=True,
                             extra_compile_args=["-O2"])])
