"""The UsdPreviewSurface preview: what the exported USD will look like, from the USD mapping itself.

render(MTL, --model usdpreviewsurface) is render(the exported USD), usda and usdz; the GPU
program matches its float64 reference; hard cases stay finite; the light units match the
Blinn-Phong preview's diffuse term."""

from __future__ import annotations

import os
import shutil

import numpy as np
import OpenImageIO as oiio
import pytest

from helpers import SAMPLES, STUDIO
from mtlstudio.cli import main
from mtlstudio.geometry.model import get_mesh
from mtlstudio.mtl.document import parse
from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Light, Scene, Settings

pytest.importorskip("moderngl")

NAMES = [m.name for m in parse(open(STUDIO, "rb").read()).materials]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("usdprev")
    shutil.copytree(SAMPLES, tmp / "s", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    lib = tmp / "s" / "studio.mtl"
    assert main(["convert", str(lib), "-o", str(tmp / "s"), "--force"]) == 0  # usda beside the library
    assert main(["convert", str(lib), "-o", str(tmp / "z"), "--format", "usdz"]) == 0
    return tmp, lib


def _pixels(path):
    return oiio.ImageBuf(str(path)).get_pixels(oiio.UINT8)


@pytest.mark.parametrize("name", NAMES)
def test_the_mtl_preview_is_the_exported_usd_preview(exported, name):
    tmp, lib = exported
    args = ["-m", name, "--size", "48"]
    assert main(["render", str(lib), "--model", "usdpreviewsurface", *args, "-o", str(tmp / f"{name}-mtl.png")]) == 0
    assert main(["render", str(tmp / "s" / "studio.usda"), *args, "-o", str(tmp / f"{name}-usda.png")]) == 0
    assert main(["render", str(tmp / "z" / "studio.usdz"), *args, "-o", str(tmp / f"{name}-usdz.png")]) == 0
    a = _pixels(tmp / f"{name}-mtl.png")
    assert np.array_equal(a, _pixels(tmp / f"{name}-usda.png"))
    assert np.array_equal(a, _pixels(tmp / f"{name}-usdz.png"))


@pytest.mark.parametrize("name", NAMES)
def test_the_gpu_matches_the_float64_reference(name):
    from mtlstudio.usd.look import render_surface_of

    mat = next(m for m in parse(open(STUDIO, "rb").read()).materials if m.name == name)
    scene = Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0)))
    s = Settings(size=48, model="usdpreviewsurface", filtering="bilinear")  # (the reference samples bilinearly)
    gpu, _ = render_surface_of(mat, SAMPLES, get_mesh("sphere"), scene, s)
    ref, _ = render_surface_of(mat, SAMPLES, get_mesh("sphere"), scene, s, reference=True)
    assert np.all(np.isfinite(gpu)) and np.all(np.isfinite(ref))
    d = np.abs(gpu - ref)
    assert d.mean() < 3e-3 and np.percentile(d, 99) < 0.06, (d.mean(), np.percentile(d, 99))


@pytest.mark.parametrize("text", [
    "Kd 1 1 1\nKs 1 1 1\nNs 1e9",  # roughness -> 0: the sharpest highlight
    "Kd 50 20 0\nKe 1e4 0 0\nPm 1\nPr 0",  # HDR, metallic, mirror
    "Kd 0.5 0.5 0.5\nNi 1\nPm 1\nPr 1",  # ior 1: F0 = 0
    "Kd 0.5 0.5 0.5\nd 0\nPc 1\nPcr 0",  # invisible, clearcoat mirror
])
def test_hard_cases_stay_finite(tmp_path, text):
    from mtlstudio.usd.look import render_surface_of

    mat = parse(f"newmtl m\n{text}\n".encode()).materials[0]
    lights = DEFAULT_LIGHTS + (Light("point", (0.0, 0.0, 1.0), attenuation=(0.0, 0.0, 1.0)),)  # a light on the surface
    scene = Scene(lights, (1e4, 0.0, 0.0), Camera((0.0, 0.0, 3.0)))
    for reference in (False, True):
        img, _ = render_surface_of(mat, str(tmp_path), get_mesh("sphere"), scene,
                                   Settings(size=32, model="usdpreviewsurface"), reference=reference)
        assert np.all(np.isfinite(img)), (text, reference)


def test_light_units_match_the_blinn_phong_diffuse_term(tmp_path):
    """A matte material under one white light along the view: the centre pixel is Kd in both models."""
    from mtlstudio.preview.pipeline import render_material
    from mtlstudio.usd.look import render_surface_of

    mat = parse(b"newmtl m\nKd 0.5 0.25 0.75\nKs 0 0 0\nillum 1\n").materials[0]
    scene = Scene((Light("directional", (0.0, 0.0, 1.0)),), (0.0, 0.0, 0.0), Camera((0.0, 0.0, 3.0)))
    bp, _ = render_material(mat, str(tmp_path), get_mesh("sphere"), scene, Settings(size=33))
    usd, _ = render_surface_of(mat, str(tmp_path), get_mesh("sphere"), scene,
                               Settings(size=33, model="usdpreviewsurface"))
    assert np.allclose(bp[16, 16, :3], (0.5, 0.25, 0.75), atol=2e-3)
    assert np.allclose(usd[16, 16, :3], bp[16, 16, :3], atol=2e-3)


USDA = """#usda 1.0
def Material "Painted"
{
    token outputs:surface.connect = </Painted/Surface.outputs:surface>
    def Shader "Surface"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0.8, 0.1, 0.1)
        float inputs:roughness = 0.3
        float inputs:metallic = 0.0
        color3f inputs:diffuseColor.connect = </Painted/Tex.outputs:rgb>
        token outputs:surface
    }
    def Shader "Tex"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @%s@
        float3 outputs:rgb
    }
}
"""


def test_any_usd_preview_surface_renders_and_outside_textures_are_not_read(tmp_path, capsys):
    shutil.copy(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / "mine.png")
    (tmp_path / "a.usda").write_text(USDA % "mine.png")
    assert main(["render", str(tmp_path / "a.usda"), "--size", "32", "-o", str(tmp_path / "a.png")]) == 0
    outside = tmp_path / "sub"
    outside.mkdir()
    (outside / "b.usda").write_text(USDA % "../mine.png")
    assert main(["render", str(outside / "b.usda"), "-m", "Painted", "--size", "32", "-o", str(tmp_path / "b.png")]) == 0
    assert "leaves the file's folder" in capsys.readouterr().err
    assert main(["render", str(outside / "b.usda"), "-m", "Nope", "-o", str(tmp_path / "c.png")]) == 1
    assert main(["render", str(outside / "b.usda"), "--model", "phong", "-o", str(tmp_path / "c.png")]) == 1


def test_thumbs_with_the_usd_model_are_the_usd_preview(exported, tmp_path):
    tmp, lib = exported
    assert main(["thumbs", str(lib), "-o", str(tmp_path / "t"), "--size", "48", "--model", "usdpreviewsurface",
                 "--jobs", "1"]) == 0
    assert main(["render", str(lib), "-m", "glossy_plastic", "--model", "usdpreviewsurface", "--size", "48",
                 "--light", "directional:1,1,1", "-o", str(tmp_path / "r.png")]) == 0
    thumb = _pixels(tmp_path / "t" / "studio" / "glossy_plastic.png")
    plain = tmp_path / "b"
    assert main(["thumbs", str(lib), "-o", str(plain), "--size", "48", "--jobs", "1"]) == 0
    assert not np.array_equal(thumb, _pixels(plain / "studio" / "glossy_plastic.png"))  # another model
    assert len(os.listdir(tmp_path / "t" / "studio")) == len(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_each_variant_matches_the_all_features_program(name):
    """Only the inputs a material textures (and the lights the scene has) are compiled in; the
    program with every input through a texture gives the same picture within 1e-5."""
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.preview.pipeline import shared_gpu_renderer
    from mtlstudio.preview.textures import TextureLoader
    from mtlstudio.usd.look import surface_of_material

    mat = next(m for m in parse(open(STUDIO, "rb").read()).materials if m.name == name)
    r = shared_gpu_renderer()
    scene = Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0)))
    s = Settings(size=40, model="usdpreviewsurface", filtering="nearest")
    import tempfile

    with tempfile.TemporaryDirectory() as scratch:
        surf = surface_of_material(mat, SAMPLES, scratch)
        loader = TextureLoader(FileResolver(SAMPLES, allow_outside=True))
        variant = r.render(surf, scene, get_mesh("sphere"), s, loader)
        every = r.render(surf, scene, get_mesh("sphere"), s, loader, all_features=True)
    assert np.abs(variant - every).max() < 1e-5


def test_the_api_renders_the_usd_preview():
    import mtlstudio

    usd = mtlstudio.render(STUDIO, "pbr_copper", size=32, model="usdpreviewsurface")
    bp = mtlstudio.render(STUDIO, "pbr_copper", size=32)
    assert usd.shape == (32, 32, 4) and np.all(np.isfinite(usd)) and np.abs(usd - bp).max() > 0.01


def test_a_texture_gone_missing_shows_its_factor_as_usd_viewers_do(tmp_path, capsys):
    """The export writes each UsdUVTexture's inputs:fallback (white: the output is then its scale,
    the factor), so a viewer that cannot find the file shows Kd; the preview reads it the same way.
    A texture without a fallback reads USD's own (0, 0, 0, 1): black."""
    import numpy as np

    from gl_helpers import gpu
    from mtlstudio.cli import main
    from mtlstudio.images import read_image, write_image

    gpu()
    tex = np.ones((4, 4, 4), np.float32)
    write_image(str(tmp_path / "wood.png"), tex)
    (tmp_path / "m.mtl").write_text("newmtl m\nKd 0.2 0.4 0.6\nmap_Kd wood.png\nillum 1\n")
    assert main(["convert", str(tmp_path / "m.mtl"), "-o", str(tmp_path)]) == 0
    usda = tmp_path / "m.usda"
    text = usda.read_text()
    assert "float4 inputs:fallback = (1, 1, 1, 1)" in text
    (tmp_path / "wood.png").unlink()
    for name, layer in (("with", text), ("without", text.replace("float4 inputs:fallback = (1, 1, 1, 1)", ""))):
        usda.write_text(layer)
        out = tmp_path / f"{name}.exr"
        code = main(["render", str(usda), "--size", "16", "--env", "none", "--light", "none", "--ambient", "1,1,1",
                     "-o", str(out)])
        capsys.readouterr()
        assert code == 0
        px = read_image(str(out)).pixels
        centre = px[8, 8, :3]
        expect = (0.2, 0.4, 0.6) if name == "with" else (0.0, 0.0, 0.0)
        assert np.allclose(centre, expect, atol=1e-3), (name, centre)


def test_the_usd_preview_clamps_what_the_gpu_cannot_use(tmp_path, capsys):
    """Hardening U12: diffuseColor 1e300 is no Inf pixel in an EXR, NaN no silent black; each says so."""
    import numpy as np

    from gl_helpers import gpu
    from helpers import preview_surface_usda
    from mtlstudio.cli import main
    from mtlstudio.images import read_image

    gpu()
    for value, said in (("(1e30, 0.5, 0.5)", "clamped to 10000"), ("(nan, 0.5, 0.5)", "non-finite"),
                        ("(-3, 0.5, 0.5)", "clamped to 0")):
        usda = tmp_path / "m.usda"
        usda.write_text(preview_surface_usda(f"color3f inputs:diffuseColor = {value}", "float inputs:roughness = 7"))
        out = tmp_path / "m.exr"
        for extra in ((), ("--reference",)):
            code = main(["render", str(usda), "--size", "16", "-o", str(out), *extra])
            err = capsys.readouterr().err
            assert code == 0 and said in err and "roughness 7 clamped to 1" in err, err
            assert np.isfinite(read_image(str(out)).pixels).all()


@pytest.mark.parametrize("specular", ["fitted", "literal"])
def test_the_usd_look_follows_the_specular_mapping_of_the_export(tmp_path, capsys, specular):
    """render --model usdpreviewsurface --specular X is the picture of convert --specular X's USD."""
    import numpy as np

    from gl_helpers import gpu
    from mtlstudio.cli import main
    from mtlstudio.images import read_image

    gpu()
    lib = os.path.join(SAMPLES, "studio.mtl")
    look, usd = tmp_path / "look.exr", tmp_path / "usd.exr"
    flags = ["--size", "48", "--env", "none", "-m", "glossy_plastic"]
    assert main(["render", lib, "--model", "usdpreviewsurface", "--specular", specular, *flags, "-o", str(look)]) == 0
    assert main(["convert", lib, "-o", str(tmp_path / "out"), "--specular", specular]) == 0
    assert main(["render", str(tmp_path / "out" / "studio.usda"), "--allow-outside", *flags, "-o", str(usd)]) == 0
    capsys.readouterr()
    assert np.array_equal(read_image(str(look)).pixels, read_image(str(usd)).pixels)


def _two_texel_material(folder, wrap: str = "repeat", transform: str = "float2 inputs:scale = (3, 1)\n"
                       "        float2 inputs:translation = (-1, 0)") -> str:
    """A usda of a material whose diffuseColor is a 2 x 1 texture (red | green), through a
    UsdTransform2d; lit by ambient light alone, a plane seen square-on shows the texture's st."""
    import numpy as np

    from mtlstudio.images import write_image

    write_image(str(folder / "rg.png"), np.array([[[1, 0, 0, 1], [0, 1, 0, 1]]], np.float32))
    (folder / "m.usda").write_text(f"""#usda 1.0
def Material "M"
{{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/T.outputs:rgb>
        color3f inputs:specularColor = (0, 0, 0)
        int inputs:useSpecularWorkflow = 1
        token outputs:surface
    }}
    def Shader "T"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @rg.png@
        token inputs:wrapS = "{wrap}"
        token inputs:wrapT = "{wrap}"
        token inputs:sourceColorSpace = "raw"
        float2 inputs:st.connect = </M/X.outputs:result>
        float3 outputs:rgb
    }}
    def Shader "X"
    {{
        uniform token info:id = "UsdTransform2d"
        {transform}
        float2 outputs:result
    }}
}}
""")
    return str(folder / "m.usda")


def _plane_rows(usda: str, folder, capsys) -> list:
    """The middle row (and column) of the plane, seen square-on filling a 48-px frame, on the GPU
    (nearest filtering) and in the float64 reference: ``[(row, column)]``."""
    from mtlstudio.cli import main
    from mtlstudio.images import read_image

    flags = ["--mesh", "plane", "--size", "48", "--env", "none", "--light", "none", "--ambient", "1,1,1",
             "--camera", "0,0,2.4142136", "--filter", "nearest"]
    out = []
    for extra in ((), ("--reference",)):
        path = folder / f"w{len(out)}.exr"
        assert main(["render", usda, *flags, "-o", str(path), *extra]) == 0, capsys.readouterr()
        px = read_image(str(path)).pixels[..., :3]
        out.append((px[24], px[:, 24]))
    return out


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror", "black"])
def test_usduvtexture_wrap_modes_on_the_gpu_and_in_the_reference(tmp_path, capsys, wrap):
    """UsdUVTexture wrapS / wrapT over st from -1 to 2: each third of the picture shows what the
    mode says, the GPU and the float64 reference alike."""
    import numpy as np

    from gl_helpers import gpu

    gpu()
    red, green, black = (1, 0, 0), (0, 1, 0), (0, 0, 0)
    # texel centres: red at st' 0.25 (column 19.5), green at 0.75 (27.5); outside: st' -0.75 (3.5) and 1.75 (43.5)
    left = {"repeat": red, "clamp": red, "mirror": green, "black": black}[wrap]
    right = {"repeat": green, "clamp": green, "mirror": red, "black": black}[wrap]
    for row, _ in _plane_rows(_two_texel_material(tmp_path, wrap), tmp_path, capsys):
        # (within 0.1: the reference filters bilinearly, 1/16 of the neighbour texel at these pixels)
        assert np.allclose(row[[19, 20]], red, atol=0.1) and np.allclose(row[[27, 28]], green, atol=0.1)
        assert np.allclose(row[[3, 4]], left, atol=0.1) and np.allclose(row[[43, 44]], right, atol=0.1), \
            (wrap, row[[3, 4, 43, 44]])


def test_usdtransform2d_scales_then_rotates_then_translates(tmp_path, capsys):
    """rotation 90: the red | green split, along s, runs along t; scale (1, 2) applies before it (its
    y is the rotated s), translation after it."""
    import numpy as np

    from gl_helpers import gpu

    gpu()
    usda = _two_texel_material(tmp_path, "clamp", "float2 inputs:scale = (1, 2)\n        float inputs:rotation = 90\n"
                                                  "        float2 inputs:translation = (1, 0)")
    # st' = R90 (u, 2 v) + (1, 0) = (1 - 2 v, u): s' runs down the plane from 1 (v = 0) to -1 (v = 1)
    for row, col in _plane_rows(usda, tmp_path, capsys):
        assert np.ptp(row, axis=0).max() < 0.1  # along u nothing changes (t' = u: one texel row)
        low_v, high_v = col[3], col[44]  # (read_image's rows run up, as GL's: 3 is v near 0, s' near 1)
        assert np.allclose(low_v, (0, 1, 0), atol=0.1) and np.allclose(high_v, (1, 0, 0), atol=0.1), (low_v, high_v)
