"""Mipmap chains made on the CPU: against a float64 reference, and as GL sees them."""

from __future__ import annotations

import numpy as np
import pytest

from gl_helpers import gpu
from mtlstudio.preview import mipmaps

pytestmark = pytest.mark.skipif(not mipmaps.NATIVE, reason="the native mipmap extension was not built "
                                                            "(no C compiler at install)")


def _srgb_to_linear(c):
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _linear_to_srgb(c):
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def reference_chain(px: np.ndarray, srgb: bool) -> list[np.ndarray]:
    """float64: each level a 2 x 2 box of the one above (GL sizes; odd edges left out, a side of 1
    used twice), sRGB colour averaged in linear light, halves rounded up."""
    levels = []
    cur = px.astype(np.float64)  # codes
    while cur.shape[0] > 1 or cur.shape[1] > 1:
        h, w = cur.shape[:2]
        ys = np.repeat(np.arange(max(1, h // 2)) * 2, 2).reshape(-1, 2) + ([0, 1] if h > 1 else [0, 0])
        xs = np.repeat(np.arange(max(1, w // 2)) * 2, 2).reshape(-1, 2) + ([0, 1] if w > 1 else [0, 0])
        quad = cur[ys[:, :, None, None], xs[None, None, :, :]]  # (h', 2, w', 2, 4)
        codes = np.floor((quad.sum(axis=(1, 3)) + 2) / 4)  # exact in float64
        if srgb:
            lin = _srgb_to_linear(quad[..., :3] / 255.0).mean(axis=(1, 3))
            codes[..., :3] = np.floor(_linear_to_srgb(lin) * 255.0 + 0.5)
        cur = np.clip(codes, 0, 255)
        levels.append(cur.astype(np.uint8))
    return levels


@pytest.mark.parametrize("shape", [(1, 1), (1, 7), (7, 1), (5, 3), (64, 64), (250, 249), (130, 384)])
@pytest.mark.parametrize("srgb", [True, False])
def test_chain_matches_the_float64_reference(shape, srgb):
    rng = np.random.default_rng(sum(shape) + srgb)
    px = rng.integers(0, 256, (*shape, 4), dtype=np.uint8)
    got = mipmaps.chain(px, shape[1], shape[0], srgb)
    want = reference_chain(px, srgb)
    assert len(got) == len(want) == int(np.floor(np.log2(max(shape))))
    if not got:  # 1 x 1: no level below
        return
    diff = np.concatenate([np.abs(np.frombuffer(g, np.uint8).astype(int) - w.reshape(-1).astype(int))
                           for g, w in zip(got, want)])
    assert diff.max() <= (1 if srgb else 0)  # sRGB: the 16-bit tables round at a code's boundary
    assert (diff == 0).mean() > 0.99


def test_chain_of_a_flat_image_stays_flat_and_linear_light_is_used():
    px = np.zeros((4, 4, 4), np.uint8)
    px[::2, ::2] = px[1::2, 1::2] = 255  # a black / white checker
    half = np.frombuffer(mipmaps.chain(px, 4, 4, True)[0], np.uint8).reshape(2, 2, 4)
    assert (half[..., :3] == 188).all()  # sRGB of linear 0.5, not 128 (averaged codes)
    raw = np.frombuffer(mipmaps.chain(px, 4, 4, False)[0], np.uint8).reshape(2, 2, 4)
    assert (raw == 128).all()


def test_chain_refuses_a_wrong_size():
    with pytest.raises(ValueError, match="bytes for a 4 x 4 RGBA image"):
        mipmaps.chain(b"\0" * 10, 4, 4, True)


def test_levels_reach_gl():
    """Every level the CPU made is the one GL samples (textureLod at that level)."""
    r = gpu()
    ctx = r.ctx
    with ctx:
        rng = np.random.default_rng(7)
        px = rng.integers(0, 256, (32, 48, 4), dtype=np.uint8)
        tex = ctx.texture((48, 32), 4, px, internal_format=0x8058)  # RGBA8: levels compared raw
        uploader = mipmaps.LevelUploader()
        assert uploader.upload(tex, 0x8058, px, 48, 32, False)
        import moderngl

        tex.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        prog = ctx.program(
            vertex_shader="#version 330\nvoid main(){vec2 p[3]=vec2[](vec2(-1,-1),vec2(3,-1),vec2(-1,3));"
                          "gl_Position=vec4(p[gl_VertexID],0,1);}",
            fragment_shader="#version 330\nuniform sampler2D t;uniform int lod;out vec4 c;"
                            "void main(){c=texelFetch(t,ivec2(gl_FragCoord.xy),lod);}")
        vao = ctx.vertex_array(prog, [])
        for lod, want in enumerate(mipmaps.chain(px, 48, 32, False), 1):
            w, h = max(1, 48 >> lod), max(1, 32 >> lod)
            fbo = ctx.simple_framebuffer((w, h))
            fbo.use()
            # (the shared renderer's state from an earlier test must not decide what is drawn here)
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
            ctx.scissor = None
            tex.use(0)
            prog["t"], prog["lod"] = 0, lod
            vao.render(vertices=3)
            got = np.frombuffer(fbo.read(components=4), np.uint8)
            assert np.array_equal(got, np.frombuffer(want, np.uint8)), lod
            fbo.release()
        tex.release()


def test_cpu_and_driver_mipmaps_render_alike():
    """A minified texture drawn with the CPU chain and with glGenerateMipmap: the same picture."""
    from mtlstudio.preview import Settings, render_material
    from mtlstudio.preview.gpu import GLRenderer
    from mtlstudio.geometry.model import get_mesh
    from mtlstudio.mtl.document import parse
    from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Scene
    import os

    cpu = gpu()
    driver = GLRenderer(cpu_mipmaps=False)
    samples = os.path.join(os.path.dirname(os.path.dirname(__file__)), "samples")
    doc = parse(b"newmtl m\nKd 1 1 1\nmap_Kd -s 8 8 1 textures/checker_diffuse.png\n")
    scene = Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0)))
    imgs = []
    for r in (cpu, driver):
        img, _ = render_material(doc.materials[0], samples, get_mesh("sphere"), scene, Settings(size=96), renderer=r)
        imgs.append(img)
    driver.ctx.release()
    diff = np.abs(imgs[0] - imgs[1])
    assert diff.mean() < 2e-3 and diff.max() < 0.1
