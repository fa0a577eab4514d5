"""Mipmap chains made on the CPU and given to GL level by level.

Mesa's llvmpipe builds a chain by rendering each level with a blit shader (the largest cost of a
textured thumbnail after decoding); ``native_mipmaps.chain`` makes the same 2 x 2 box chain, sRGB
colour averaged in linear light, several times faster (docs/benchmarks.md, design measurements).
moderngl cannot define levels 1..n of a texture, so they are uploaded with ``glTexImage2D`` from
GLVND's ``libOpenGL`` (it dispatches to the current context, EGL or GLX).  Where either is missing
the driver's ``glGenerateMipmap`` is used, as before.
"""

from __future__ import annotations

import ctypes

try:
    from mtlstudio.preview import native_mipmaps
except ImportError:  # pragma: no cover - depends on the build
    native_mipmaps = None

#: whether mipmap chains can be made on the CPU (the extension was built)
NATIVE = native_mipmaps is not None

GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_WIDTH = 0x1000
GL_RGBA = 0x1908
GL_UNSIGNED_BYTE = 0x1401


def chain(pixels, width: int, height: int, srgb: bool) -> list[bytes]:
    """Levels 1, 2, ... 1 x 1 of an (h, w, 4) uint8 image (C-contiguous)."""
    return native_mipmaps.chain(pixels, width, height, srgb)


class LevelUploader:
    """Defines a texture's mipmap levels from CPU data; ``upload`` returns False when it cannot
    (then the caller asks the driver).  The first upload is checked by asking GL for the width of
    level 1: a context GLVND does not dispatch to would ignore the calls silently."""

    def __init__(self):
        self.ok = NATIVE
        self._checked = False
        self._gl = None
        if self.ok:
            try:
                gl = ctypes.CDLL("libOpenGL.so.0")
                gl.glTexImage2D.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                            ctypes.c_int, ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p]
                gl.glTexImage2D.restype = None
                gl.glGetTexLevelParameteriv.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_uint,
                                                        ctypes.POINTER(ctypes.c_int)]
                gl.glGetTexLevelParameteriv.restype = None
                self._gl = gl
            except (OSError, AttributeError):
                self.ok = False

    def upload(self, tex, internal_format: int, pixels, width: int, height: int, srgb: bool) -> bool:
        if not self.ok:
            return False
        levels = chain(pixels, width, height, srgb)
        # glTexImage2D defines levels of the texture bound to the active unit: the one moderngl itself
        # binds to when it makes a texture, which no program samples (unit 0 would replace a map the
        # draw has bound there: the wrong texture shown when a material has two maps)
        tex.use(tex.ctx.default_texture_unit)
        w, h = width, height
        for i, data in enumerate(levels, 1):
            w, h = max(1, w // 2), max(1, h // 2)
            self._gl.glTexImage2D(GL_TEXTURE_2D, i, internal_format, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, data)
        if not self._checked and levels:
            got = ctypes.c_int(-1)
            self._gl.glGetTexLevelParameteriv(GL_TEXTURE_2D, 1, GL_TEXTURE_WIDTH, ctypes.byref(got))
            self._checked = True
            if got.value != max(1, width // 2):
                self.ok = False
                return False
        return True
