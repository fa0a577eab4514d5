"""The appearance measure: does the exported USD look like the Blinn-Phong preview the artist
tuned?  A material's two previews, drawn alike, and their mean CIE76 difference
(``preview/appearance.py``); ``measure`` runs it over the materials of some folders, as
``benchmarks/bench_appearance.py`` and ``tests/test_appearance.py`` do (docs/usd-mapping.md)."""

from __future__ import annotations

import glob
import os

from mtlstudio.usd.look import render_surface_of

#: statements of the PBR extension: a material that has them is not tuned in Blinn-Phong
PBR = ("Pr", "Pm", "Pc", "Ps", "map_Pr", "map_Pm")
SIZE = 96


def appearance_difference(material, folder: str, scene, settings, *, renderer=None,
                          specular: str = "fitted") -> tuple[float, list]:
    """``(mean CIE76 difference, reasons)`` between a material's Blinn-Phong preview and the
    UsdPreviewSurface preview of its export, drawn alike (``preview/appearance.py``): how far the
    exported USD looks from what the artist tuned; ``reasons`` say what the export cannot carry."""
    from dataclasses import replace as changed

    from mtlstudio.preview.appearance import image_delta_e
    from mtlstudio.preview.pipeline import prepare_material, render_material

    bp, _ = render_material(material, folder, mesh_of(settings), scene, changed(settings, model="blinn-phong"),
                            renderer=renderer)
    usd, _ = render_surface_of(material, folder, mesh_of(settings), scene, changed(settings, model="usdpreviewsurface"),
                               renderer=renderer, specular=specular)
    return image_delta_e(bp, usd), differences(prepare_material(material)[0], scene)


def mesh_of(settings):
    from mtlstudio.geometry.meshes import thumbnail_sphere

    return thumbnail_sphere(settings.size)


def differences(pm, scene) -> list:
    """What a Blinn-Phong material has that its UsdPreviewSurface cannot show the same way."""
    why = []
    if pm.lighting == 0:
        why.append("illum 0 (unlit): UsdPreviewSurface is always lit")
    if max(scene.ambient) > 0 and max(abs(a - d) for a, d in zip(pm.Ka, pm.Kd)) > 0.05:
        why.append("Ka differs from Kd: USD has no ambient colour (its ambient light falls on diffuseColor)")
    if pm.lighting >= 2 and max(pm.Ks) > 0 and pm.Ns < 10:
        why.append(f"Ns {pm.Ns:g}: a Blinn-Phong lobe wider than any GGX lobe")
    if max(pm.Ks) > 1:
        why.append("Ks above 1: specularColor is at most 1")
    if pm.reflection:
        why.append(f"illum {pm.illum} reflects: the USD has no reflection term of its own")
    if "bump" in pm.maps:
        why.append("bump: baked into a normal map (its scale is an estimate)")
    return why


def materials(folders):
    """(path, material) of every material the measure takes, and how many were left out and why."""
    out, left = [], {"PBR": 0, "Ns < 1 with Ks": 0}
    for folder in folders:
        for path in sorted(glob.glob(os.path.join(folder, "**", "*.mtl"), recursive=True)):
            if os.path.basename(path).startswith("."):
                continue
            from mtlstudio.mtl.document import parse

            with open(path, "rb") as f:
                doc = parse(f.read())
            for m in doc.materials:
                if any(m.get(k) is not None for k in PBR):
                    left["PBR"] += 1
                    continue
                ks, ns = m.get("Ks"), m.get("Ns")
                if ks is not None and max(ks.rgb) > 0 and (ns if ns is not None else 0.0) < 1.0:
                    left["Ns < 1 with Ks"] += 1
                    continue
                out.append((path, m))
    return out, left


def measure(mats, env, specular="fitted", ambient=(0.0, 0.0, 0.0)):
    """[(dE, path, name, reasons)] under ``env`` (an Environment or None)."""
    from mtlstudio.preview.pipeline import prepare_scene, shared_gpu_renderer
    from mtlstudio.preview.scene import DEFAULT_LIGHTS, Camera, Scene, Settings
    scene = prepare_scene(Scene(DEFAULT_LIGHTS, ambient, Camera(), environment=env))[0]
    settings = Settings(size=SIZE)
    renderer = shared_gpu_renderer()
    rows = []
    for path, m in mats:
        de, why = appearance_difference(m, os.path.dirname(path), scene, settings, renderer=renderer,
                                             specular=specular)
        rows.append((de, path, m.display_name, why))
    return rows
