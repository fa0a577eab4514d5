"""Every pair of maps, under every filter, on the GPU against the float64 reference (issue 25):
each map a texture of its own constant texel, so that any filter gives the same value and a texture
bound to another map's unit (a mipmap upload over unit 0) shows as a wrong colour."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from gl_helpers import gpu
from mtlstudio.images import write_image
from mtlstudio.mtl.resolver import FileResolver
from mtlstudio.preview.material import MapSlot, PreviewMaterial
from mtlstudio.preview.reference import ReferenceRenderer
from mtlstudio.preview.scene import Camera, Scene, Settings, parse_light
from mtlstudio.preview.surface import SurfaceInputs, TextureInput
from mtlstudio.preview.textures import TextureLoader
from mtlstudio.previewsurface import COLOUR_INPUTS, DEFAULTS
from mtlstudio.geometry.meshes import sphere

#: the texel of each Blinn-Phong map (8-bit PNG, sRGB for colour maps)
BP_TEXELS = {"map_Ka": (255, 64, 0), "map_Kd": (40, 200, 90), "map_Ks": (90, 30, 220), "map_Ke": (250, 250, 20),
             "map_Ns": (128, 128, 128), "map_d": (160, 160, 160), "norm": (200, 128, 230), "bump": (128, 128, 128)}
USD_TEXELS = {"diffuseColor": (230, 60, 30), "emissiveColor": (10, 40, 160), "specularColor": (120, 220, 40),
              "metallic": (180, 180, 180), "roughness": (90, 90, 90), "clearcoat": (200, 200, 200),
              "clearcoatRoughness": (60, 60, 60), "opacity": (210, 210, 210), "occlusion": (230, 230, 230),
              "normal": (90, 160, 230)}
FILTERS = ("nearest", "bilinear", "trilinear")
SCENE = Scene((parse_light("directional:1,1,2"), parse_light("point:-1,1,2:0.6,0.6,0.6")), (0.2, 0.2, 0.2),
              Camera())


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps")
    for name, rgb in {**BP_TEXELS, **USD_TEXELS}.items():
        px = np.zeros((16, 16, 4), np.float32)
        px[..., :3] = np.asarray(rgb, np.float32) / 255.0
        px[..., 3] = 1.0
        write_image(str(d / f"{name}.png"), px)
    return d


def loader(folder):
    return TextureLoader(FileResolver(str(folder)))  # (a new one: every texture uploaded again)


def compare(mat, folder, filtering):
    r = gpu()
    mesh = sphere(48, 24)
    settings = Settings(size=40, filtering=filtering, model="usdpreviewsurface" if isinstance(mat, SurfaceInputs)
                        else "blinn-phong")
    g = r.render(mat, SCENE, mesh, settings, loader(folder))
    f = ReferenceRenderer().render(mat, SCENE, mesh, settings, loader(folder))
    cov = (g[..., 3] > 0.5) & (f[..., 3] > 0.5)  # (an opacity map makes the covered pixels translucent)
    assert cov.sum() > 500
    return float(np.percentile(np.abs(g[cov] - f[cov]), 99))


@pytest.mark.parametrize("pair", list(itertools.combinations(BP_TEXELS, 2)), ids="+".join)
def test_blinn_phong_map_pairs(folder, pair):
    maps = {k: MapSlot(k, f"{k}.png", k in ("map_Ka", "map_Kd", "map_Ks", "map_Ke")) for k in pair}
    mat = PreviewMaterial("pair", Ka=(1.0, 1.0, 1.0), Kd=(1.0, 1.0, 1.0), Ks=(0.8, 0.8, 0.8), Ke=(0.3, 0.3, 0.3),
                          Ns=30.0, opacity=1.0, illum=2, maps=maps)
    for filtering in FILTERS:
        assert compare(mat, folder, filtering) < 0.02, (pair, filtering)


@pytest.mark.parametrize("pair", list(itertools.combinations(USD_TEXELS, 2)), ids="+".join)
def test_usd_preview_surface_map_pairs(folder, pair):
    textures = {k: TextureInput(k, str(folder / f"{k}.png"), "rgb" if k in COLOUR_INPUTS else "r",
                                k in COLOUR_INPUTS) for k in pair}
    if "normal" in textures:
        textures["normal"] = TextureInput("normal", str(folder / "normal.png"), "rgb", False,
                                          (2.0, 2.0, 2.0, 1.0), (-1.0, -1.0, -1.0, 0.0))
    mat = SurfaceInputs("pair", dict(DEFAULTS), textures)
    for filtering in FILTERS:
        assert compare(mat, folder, filtering) < 0.02, (pair, filtering)
