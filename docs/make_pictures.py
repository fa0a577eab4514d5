"""Regenerate the pictures of docs/rendering.md (deterministic on the same machine).

Run: ``python docs/make_pictures.py``.  Writes PNGs under docs/images/.
"""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from mtlstudio import parse  # noqa: E402
from mtlstudio.preview import (DEFAULT_LIGHTS, PreviewMaterial, Scene, Settings, parse_light, preview_material, shared_gpu_renderer)
from mtlstudio.images import write_image  # noqa: E402
from mtlstudio.geometry.meshes import Mesh, plane, sphere  # noqa: E402
from mtlstudio.preview.reference import ReferenceRenderer  # noqa: E402
from mtlstudio.preview.textures import TextureLoader  # noqa: E402
from mtlstudio.mtl.resolver import FileResolver  # noqa: E402

OUT = os.path.join(HERE, "images")
SIZE = 160


def _cancel() -> Mesh:
    m = plane()
    m.normals[:] = [[0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 0, -1]]
    return m


def _zero() -> Mesh:
    m = plane()
    m.normals[:] = 0.0
    return m


SHINY = PreviewMaterial(Ka=(0.1, 0.1, 0.1), Kd=(0.6, 0.5, 0.4), Ks=(1, 1, 1), Ns=64.0)
MIXED = (parse_light("point:2,2,2:1,1,1:1,0.1,0.05"), parse_light("spot:0,3,3:0,-1,-1:1,0.9,0.8:10,25:1,0,0.02"),
         parse_light("directional:1,1,2:1,1,1:id=0.7:is=1"))
HARD = {
    "ns0": ("Ns 0 (pow(0, 0))", PreviewMaterial(Kd=(0.5,) * 3, Ks=(1,) * 3, Ns=0.0), DEFAULT_LIGHTS, "sphere", {}),
    "ns1e5": ("Ns 100000", PreviewMaterial(Kd=(0.5,) * 3, Ks=(1,) * 3, Ns=1e5), DEFAULT_LIGHTS, "sphere", {}),
    "behind": ("light behind the surface", SHINY, (parse_light("directional:0,0,-1"),), "sphere", {}),
    "grazing": ("grazing light", SHINY, (parse_light("directional:1,0,0.02"),), "sphere", {}),
    "on_surface": ("point light on the surface, kc 0", SHINY, (parse_light("point:0,0,1:1,1,1:0,0,1"),),
                   "sphere", {}),
    "zero_normals": ("zero-length normals", SHINY, MIXED, "zero", {}),
    "cancel": ("normals that interpolate to zero", SHINY, MIXED, "cancel", {}),
    "flat_scale": ("scale 1, 0.01, 1", SHINY, MIXED, "sphere", {"scale": (1.0, 0.01, 1.0)}),
    "singular": ("scale 1, 0, 1 (singular)", SHINY, MIXED, "sphere", {"scale": (1.0, 0.0, 1.0)}),
    "hdr": ("HDR: Kd 4 2 1, light 10 (PNG clamps)", PreviewMaterial(Kd=(4, 2, 1), Ks=(3, 3, 3), Ns=20),
            (parse_light("directional:1,1,1:10,10,10"),), "sphere", {}),
}


def environment_pictures(gpu, env, mesh, doc, loader):
    """The studio environment itself, copper in front of it, and sharpness blurring a reflection."""
    import numpy as np

    from mtlstudio.usd.look import render_surface_of

    px = np.concatenate([env.pixels, np.ones(env.pixels.shape[:2] + (1,), np.float32)], axis=-1)
    write_image(os.path.join(OUT, "env_studio.png"), px[::2, ::2] * np.float32(0.7))
    scene = Scene(DEFAULT_LIGHTS, environment=env)
    bg = Settings(size=2 * SIZE, msaa=4, model="usdpreviewsurface", background="env")
    img, _ = render_surface_of(doc.material("pbr_copper"), os.path.join(ROOT, "samples"), mesh, scene, bg,
                               renderer=gpu)
    write_image(os.path.join(OUT, "env_copper.png"), img)
    for sharp in (1000, 200, 60, 5):
        chrome = PreviewMaterial(Kd=(0.02,) * 3, Ks=(0.9,) * 3, Ns=400.0, illum=3, sharpness=float(sharp))
        img = gpu.render(chrome, scene, mesh, Settings(size=SIZE, msaa=4), loader)
        write_image(os.path.join(OUT, f"refl_sharpness_{sharp}.png"), img)


def main():
    os.makedirs(OUT, exist_ok=True)
    gpu, ref = shared_gpu_renderer(), ReferenceRenderer()
    meshes = {"sphere": sphere(), "zero": _zero(), "cancel": _cancel(), "plane": plane()}
    doc = parse(open(os.path.join(ROOT, "samples", "studio.mtl"), "rb").read())
    loader = TextureLoader(FileResolver(os.path.join(ROOT, "samples")))
    from mtlstudio.preview.environment import studio
    from mtlstudio.usd.look import render_surface_of

    env = studio()
    lit = Scene(DEFAULT_LIGHTS, environment=env)  # (what render and thumbs draw by default)
    for m in doc.materials:
        img = gpu.render(preview_material(m), lit, meshes["sphere"], Settings(size=SIZE, msaa=4), loader)
        write_image(os.path.join(OUT, f"sample_{m.name}.png"), img)
        # and what its exported USD looks like (the UsdPreviewSurface preview, through the export): under
        # the same direct light alone, and with the studio environment too
        for name, scene in (("sample_usd", Scene(DEFAULT_LIGHTS)), ("sample_usdenv", lit)):
            usd, _ = render_surface_of(m, os.path.join(ROOT, "samples"), meshes["sphere"], scene,
                                       Settings(size=SIZE, msaa=4, model="usdpreviewsurface"), renderer=gpu)
            write_image(os.path.join(OUT, f"{name}_{m.name}.png"), usd)
    environment_pictures(gpu, env, meshes["sphere"], doc, loader)
    for key, (_, mat, lights, mesh, extra) in HARD.items():
        s = Settings(size=SIZE, **extra)
        cam_scene = Scene(lights, (0.1, 0.1, 0.1))
        write_image(os.path.join(OUT, f"hard_{key}_gpu.png"), gpu.render(mat, cam_scene, meshes[mesh], s))
        write_image(os.path.join(OUT, f"hard_{key}_ref.png"), ref.render(mat, cam_scene, meshes[mesh], s))
    glossy = preview_material(doc.material("glossy_plastic"))
    for shading in ("flat", "gouraud", "phong"):
        for model in ("blinn-phong", "phong"):
            s = Settings(size=SIZE, shading=shading, model=model, msaa=4)
            img = gpu.render(glossy, Scene(DEFAULT_LIGHTS), sphere(24, 12), s)
            write_image(os.path.join(OUT, f"mode_{shading}_{model}.png"), img)
    print(f"wrote {len(os.listdir(OUT))} images to {OUT}")


if __name__ == "__main__":
    main()
