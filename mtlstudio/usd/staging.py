"""Texture files staged for a layer: named relative to the output's folder, or copied beside it
(a usdz package's ``textures/``, ``--textures copy``'s ``<stem>_textures/``), converted to PNG where
the usdz specification or USD readers need it; each file once per layer (``Author.assets``)."""

from __future__ import annotations

import os

from mtlstudio.fileio import next_free
from mtlstudio.mtl.document import display_text
from mtlstudio.usd.mapping import USDZ_IMAGE_FORMATS, file_ident, stem


def _inside(path: str, folder: str) -> bool:
    folder = os.path.abspath(folder)
    return os.path.abspath(path).startswith(folder.rstrip(os.sep) + os.sep)


def asset_path(author, path: str) -> str:
    """The asset path to write for a texture file: relative to the output's folder.  For a usdz
    package the file is staged as ``textures/<name>`` beside the layer (so the package holds it
    under that name and USD has nothing to relocate), with ``--textures copy`` as
    ``<stem>_textures/<name>``; formats the usdz spec does not allow (TGA, BMP, TIFF, DDS...)
    are converted to PNG on the way."""
    hit = author.assets.get(path)
    if hit is None:
        staged = path
        # a file name that is not UTF-8 (Latin-1 bytes) cannot be written as a USD asset path
        foreign = display_text(path) != path
        if foreign or (author.stage_dir is not None and not _inside(path, author.out_dir)):
            folder = author.stage_dir or os.path.join(author.out_dir, f"{stem(author.out_name)}_textures")
            os.makedirs(folder, exist_ok=True)
            ext = os.path.splitext(path)[1].lower()
            convert = ext not in USDZ_IMAGE_FORMATS
            ext = ".png" if convert else ext
            name = next_free(file_ident(stem(path)), author.staged_stems)
            author.staged_stems.add(name.lower())
            staged = os.path.join(folder, name + ext)
            if convert:
                from mtlstudio.images import convert_to_png

                convert_to_png(path, staged)
                author.report.warnings.append(f"texture '{display_text(os.path.basename(path))}' converted to PNG "
                                            f"({'for the usdz package' if author.usdz else 'USD readers take PNG'})")
            else:
                import shutil

                shutil.copyfile(path, staged)
            if foreign and author.stage_dir is None:
                author.report.warnings.append(
                    f"texture '{display_text(os.path.basename(path))}': its name is not UTF-8, which a USD "
                    f"asset path must be; copied as {os.path.relpath(staged, author.out_dir)}")
        hit = author.assets[path] = os.path.relpath(staged, author.out_dir).replace(os.sep, "/")
    return hit



