"""The editor's "Render thumbnails": the library as edited (unsaved edits too), never saved for it.

The same pictures as ``mtlstudio thumbs``: each material on the thumbnail sphere, under the
thumbnail lights, ``OUTDIR/<material>.png`` (names made safe and unique as the batch makes them),
rendered with the editor's own GL renderer."""

from __future__ import annotations

import os


def write_thumbnails(doc, folder: str, outdir: str, renderer, size: int = 256, allow_outside: bool = False) -> int:
    """Write a thumbnail of every material of ``doc`` (textures looked up in ``folder``) into
    ``outdir``; returns how many were written."""
    from mtlstudio.fileio import unique_names
    from mtlstudio.geometry.meshes import thumbnail_sphere
    from mtlstudio.images import write_image
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.preview.pipeline import prepare_material, prepare_scene
    from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Scene, Settings
    from mtlstudio.preview.textures import TextureLoader

    mats = doc.materials
    names, _ = unique_names([m.name for m in mats])
    mesh = thumbnail_sphere(size)
    scene = prepare_scene(Scene(DEFAULT_LIGHTS, DEFAULT_AMBIENT, Camera((0.0, 0.0, 3.0))))[0]
    loader = TextureLoader(FileResolver(folder, allow_outside=allow_outside), max_size=2 * size)
    os.makedirs(outdir, exist_ok=True)
    for mat, name in zip(mats, names):
        pm, _ = prepare_material(mat)
        renderer.render(pm, scene, mesh, Settings(size=size), loader, read=False)
        write_image(os.path.join(outdir, f"{name}.png"), renderer.read_display(alpha=True))
    return len(mats)
