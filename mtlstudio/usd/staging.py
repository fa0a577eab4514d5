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
            copy_allowed(staged, author.force)
            # (without --force the name must still be free when the copy is done: two conversions
            # into one folder never pair one asset's material with the other's texture)
            if convert:
                from mtlstudio.images import convert_to_png

                convert_to_png(path, staged, exclusive=not author.force)
                author.report.warnings.append(f"texture '{display_text(os.path.basename(path))}' converted to PNG "
                                            f"({'for the usdz package' if author.usdz else 'USD readers take PNG'})")
            else:
                copy_file(path, staged, exclusive=not author.force)
            if foreign and author.stage_dir is None:
                author.report.warnings.append(
                    f"texture '{display_text(os.path.basename(path))}': its name is not UTF-8, which a USD "
                    f"asset path must be; copied as {os.path.relpath(staged, author.out_dir)}")
        hit = author.assets[path] = os.path.relpath(staged, author.out_dir).replace(os.sep, "/")
    return hit





def copy_allowed(target: str, force: bool) -> None:
    """A copy may go to ``target``: nothing there, or (with ``force``) a regular file; never through a
    link or into a FIFO, device or folder.  ``OSError`` saying why not."""
    import stat

    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return
    name = os.path.basename(target)
    if stat.S_ISLNK(st.st_mode):
        raise OSError(1, f"{name} in the textures folder is a symbolic link: not written through")
    if not stat.S_ISREG(st.st_mode):
        raise OSError(1, f"{name} in the textures folder is not a regular file (a folder, FIFO or device): "
                         "not written")
    if not force:
        raise OSError(17, f"{name} exists in the textures folder (use --force to replace it)")


def copy_file(src: str, dst: str, *, exclusive: bool = False) -> None:
    """``src`` copied to ``dst`` atomically (a temporary name renamed into place: a failed copy, a
    full disk, leaves nothing under the final name), from an input file (``resolver.open_input``: a
    regular file within the size limit), a block at a time; ``exclusive``: only where ``dst`` is
    still free when the copy is done (``fileio.atomic_output``)."""
    from mtlstudio.fileio import atomic_output
    from mtlstudio.mtl.resolver import MAX_FILE_BYTES, open_input

    try:
        f = open_input(src)
    except OSError as e:
        raise OSError(e.errno, f"{os.path.basename(src)}: {e.strerror or e}: not copied") from None
    with f, atomic_output(dst, exclusive=exclusive) as tmp, open(tmp, "wb") as out:
        left = MAX_FILE_BYTES
        while True:
            block = f.read(1 << 20)
            if not block:
                break
            left -= len(block)
            if left < 0:
                raise OSError(27, f"{os.path.basename(src)} grew past the size limit while copied")
            out.write(block)
