"""Build of the optional native parts; everything else is in pyproject.toml.

Both extensions are optional: without a C compiler the package installs and works, OBJ files are
then read by the careful line-by-line parser (``mtlstudio.geometry.obj.NATIVE``) and mipmaps made
by the GL driver (``mtlstudio.preview.mipmaps.NATIVE``): the same results, slower.
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension(f"mtlstudio.{pkg}.{name}", [f"mtlstudio/{pkg}/{name}.c"], optional=True,
                             extra_compile_args=["-O2"])
                   for pkg, name in (("geometry", "native_scan"), ("preview", "native_mipmaps"))])
