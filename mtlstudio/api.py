"""The Python API: what the command line does, as functions a pipeline script calls
(``docs/api.md``)::

    import mtlstudio
    lib = mtlstudio.load("samples/studio.mtl")
    lib["glossy_plastic"].set("Ns", 250)
    lib.save("out.mtl")

Every function takes paths (``str`` or ``os.PathLike``) and keyword arguments that mirror the
command-line flags.  Problems with one input of a batch do not stop the batch: they are reported as
``MtlstudioWarning`` warnings (or raised together as one ``BatchError`` with ``errors="raise"``).
"""

from __future__ import annotations

import os
import warnings as _warnings
from collections.abc import Iterator

from mtlstudio.errors import BatchError, MtlstudioError, MtlstudioWarning
from mtlstudio.fileio import write_atomic
from mtlstudio.mtl.diagnostics import Diagnostic
from mtlstudio.mtl.document import Document, Material, display_text, parse
from mtlstudio.options import ConvertOptions, OptionError, RenderOptions, ThumbnailOptions, signature

__all__ = ["BatchError", "Library", "MtlstudioError", "MtlstudioWarning", "OptionError", "check", "from_usd", "load",
           "render", "thumbnails", "to_usd", "ConvertOptions", "RenderOptions", "ThumbnailOptions", "find_material"]

PathLike = str | os.PathLike


def _warn(message: str, depth: int = 0) -> None:
    """A warning attributed to the line of the caller's code that called the API (``depth``: how
    many of this module's functions stand between)."""
    _warnings.warn(message, MtlstudioWarning, stacklevel=3 + depth)


def _paths(inputs) -> list[str]:
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    return [os.fspath(p) for p in inputs]


class Library:
    """An MTL library read from a file: ``lib.materials``, ``lib["name"]`` (a ``Material`` view
    that edits only the lines it must) and ``lib.save()``.

    Attributes
    ----------
    path : str
        The file it was read from (``save()`` with no argument writes back there).
    document : Document
        The lossless document; ``document.write()`` gives its bytes.
    """

    def __init__(self, document: Document, path: str | None = None):
        self.document = document
        self.path = path

    @property
    def materials(self) -> list[Material]:
        """Every material, in file order (each has ``.name``)."""
        return self.document.materials

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.materials]

    def __getitem__(self, name: str) -> Material:
        """The material of that name (the first, when a name is repeated); ``KeyError`` if none."""
        return self.document.material(name)

    def __contains__(self, name: str) -> bool:
        return name in self.document

    def __iter__(self) -> Iterator[Material]:
        return iter(self.materials)

    def __len__(self) -> int:
        return len(self.materials)

    def __repr__(self) -> str:
        return f"Library({self.path!r}, {len(self)} materials)"

    def add(self, name: str) -> Material:
        """A new, empty material at the end of the file."""
        return self.document.add_material(name)

    def check(self) -> list[Diagnostic]:
        """What the library's text says about itself (no texture look-ups; ``mtlstudio.check`` does
        those)."""
        from dataclasses import replace

        from mtlstudio.mtl.check import check_document

        return [replace(d, path=self.path or "") for d in check_document(self.document)]

    def save(self, path: PathLike | None = None) -> str:
        """Write the library (only edited lines differ from what was read), atomically; to ``path``,
        else back to the file it came from (keeping that file's permissions).  Returns the path."""
        target = os.fspath(path) if path is not None else self.path
        if target is None:
            raise MtlstudioError("this library was not read from a file: give save() a path")
        write_atomic(target, self.document.write())
        if path is None or self.path is None:
            self.path = self.path or target
        return target


def load(path: PathLike) -> Library:
    """Read an MTL library.  Raises ``OSError`` when the file cannot be read; problems in its text
    are not errors here (see ``Library.check`` / ``check``)."""
    path = os.fspath(path)
    from mtlstudio.mtl.resolver import read_input

    return Library(parse(read_input(path)), path)


def check(path: PathLike, *, allow_outside: bool = False) -> list[Diagnostic]:
    """What ``mtlstudio check`` says of a file, as ``Diagnostic`` objects (each with ``path``, ``line``,
    ``col``, ``severity``, ``code``, ``message``): an MTL's text and texture look-ups; an OBJ's
    geometry, its libraries (their findings name the library's path) and its ``usemtl`` names; a USD
    file's usd-core validators.  Raises ``OSError`` when the file cannot be read."""
    from mtlstudio.batch.check import check_path

    return check_path(os.fspath(path), allow_outside=allow_outside)


def find_material(doc: Document, name: str | None, where: str) -> Material:
    """The named material (the first of the library without a name); ``MtlstudioError`` if none."""
    from mtlstudio.batch.render import find_material as find

    return find(doc, name, where)


def _options(cls, options, kwargs):
    """The options of one call, checked once (``OptionError`` names the keyword)."""
    try:
        return cls.build(options, **kwargs)
    except OptionError as e:  # (raised here: the caller's traceback, not the option model's)
        raise OptionError(e.name, e.flag, e.problem, e.text) from None


def render(path: PathLike, material: str | None = None, *, options: RenderOptions | None = None, **kwargs):
    """Render one material of an MTL or USD file (the first without ``material``), as ``mtlstudio
    render`` does: the Blinn-Phong preview for an MTL (``model="usdpreviewsurface"``: as the exported
    USD looks), the UsdPreviewSurface preview for a USD file.  The keywords are the command's flags
    (``RenderOptions``: ``size``, ``mesh``, ``lights``, ``ambient``, ``camera``, ``fov``, ``scale``,
    ``shading``, ``model``, ``msaa``, ``filter``, ``reference``, ``allow_outside``, ``convention``...),
    or ``options=RenderOptions(...)``; ``output``: also write the image there (.png .exr .jpg .tif).

    Returns a float32 (size, size, 4) numpy array: linear, premultiplied RGBA, row 0 at the top.
    ``lights``: ``--light`` specs (``"point:2,2,2:1,1,1"``) or ``Light`` objects (default: the
    studio rig); ``mesh``: sphere, cube, plane, ball or an OBJ path; ``reference``: the float64 renderer
    instead of OpenGL.  Warnings (a missing texture, a clamped value) are ``MtlstudioWarning``
    warnings; errors in the MTL are warnings too, and the readable statements are used.
    Raises ``OptionError`` (a bad option), ``MtlstudioError`` (no such material...) or ``OSError``.
    """
    import numpy as np

    from mtlstudio.batch.render import render_file

    opts = _options(RenderOptions, options, dict(kwargs, material=material) if material is not None else kwargs)
    path = os.fspath(path)
    where = display_text(path)
    done = render_file(path, opts)
    for d in done.errors:
        _warn(d.format(where))
    for n in done.warnings:
        _warn(f"{where}: {n}")
    image = np.ascontiguousarray(done.image, np.float32)
    if opts.output is not None:
        from mtlstudio.images import write_image

        write_image(opts.output, image)
    return image


render.__signature__ = signature(RenderOptions, leading=("path", "material"), extra={})


def _batch_report(result, errors: str, depth: int):
    from mtlstudio.mtl.document import display_text as shown

    if errors not in ("warn", "raise"):
        raise MtlstudioError(f"errors must be 'warn' or 'raise', got {errors!r}")
    for d in result.warnings:
        _warn(d.format(shown(d.path)), depth)
    if result.failures and errors == "raise":
        raise BatchError(result.failures, result.written)
    for d in result.failures:
        _warn(d.format(shown(d.path)), depth)
    return result


def to_usd(inputs, outdir: PathLike, *, options: ConvertOptions | None = None, errors: str = "warn", **kwargs):
    """Convert MTL libraries and OBJ assets (files, folders, globs) to USD, as ``mtlstudio convert``
    does: ``outdir/<input stem>.<format>`` for each (usda, usdc or usdz); USD inputs come back as
    MTL (see ``from_usd``).  The keywords are the command's flags (``ConvertOptions``: ``format``,
    ``jobs``, ``force``, ``roughness``, ``convention``, ``scheduler``, ``allow_outside``,
    ``textures``), or ``options=ConvertOptions(...)``.

    Returns a ``BatchResult``: the list of paths written, with ``failures``, ``warnings`` and
    ``notes`` as ``Diagnostic`` objects.  Failures are ``MtlstudioWarning`` warnings, or one
    ``BatchError`` at the end with ``errors="raise"``.  ``textures="copy"`` copies the textures into
    ``outdir/<stem>_textures/`` so that ``outdir`` can be moved on its own; ``convention``: how the
    maps are meant (``"spec"``, ``"blender"`` or ``"auto"``: the file's header); ``roughness``: the
    Ns formula (None: beckmann, blender's for a Blender file); ``scheduler``: run on a Dask cluster
    (``"tcp://host:8786"``, or ``"local:N"``; needs ``mtlstudio[distributed]``)."""
    return _to_usd(inputs, outdir, _options(ConvertOptions, options, kwargs), errors)


to_usd.__signature__ = signature(ConvertOptions, leading=("inputs", "outdir"), extra={"errors": "warn"})


def _to_usd(inputs, outdir, opts: ConvertOptions, errors: str):
    from mtlstudio.batch.cluster import ClusterError
    from mtlstudio.batch.convert import convert_batch

    try:
        result = convert_batch(_paths(inputs), os.fspath(outdir), opts)
    except ClusterError as e:
        raise MtlstudioError(str(e)) from None
    return _batch_report(result, errors, 2)


def from_usd(inputs, outdir: PathLike, *, roughness: str | None = None, force: bool = False, jobs: int | None = None,
             errors: str = "warn", scheduler: str | None = None, format: str = "mtl", convention: str = "auto"):
    """UsdPreviewSurface materials of USD files (usda, usdc, usdz) back to MTL libraries:
    ``outdir/<input stem>.mtl`` for each; with ``format="obj"`` their meshes too, as
    ``outdir/<input stem>.obj`` beside the MTL (``convert --format obj``).  ``roughness``: the Ns
    formula (None: Blender's for a file Blender wrote, else beckmann); ``convention``: whose USD it
    is (``auto``, ``blender``, ``spec``).  Returns the paths written (a ``BatchResult``)."""
    from mtlstudio import kinds

    paths = _paths(inputs)
    not_usd = [p for p in paths if kinds.kind_of(p) != kinds.USD]
    if not_usd:
        raise MtlstudioError(f"not a USD file: {', '.join(not_usd)} (to_usd converts MTL and OBJ)")
    if format not in ("mtl", "obj"):
        raise OptionError("format", "--format", f"must be mtl or obj, got {format!r}")
    opts = _options(ConvertOptions, None, dict(roughness=roughness, force=force, jobs=jobs, scheduler=scheduler,
                                               convention=convention, **({"format": "obj"} if format == "obj" else {})))
    return _to_usd(paths, outdir, opts, errors)


def thumbnails(inputs, outdir: PathLike, *, options: ThumbnailOptions | None = None, errors: str = "warn", **kwargs):
    """Thumbnails as ``mtlstudio thumbs`` makes them: ``outdir/<library>/<material>.<format>`` for
    each material of an MTL, ``outdir/<model>.<format>`` for each OBJ and each USD asset, and with
    ``sheet`` a contact sheet ``outdir/<library>.<format>``.  The keywords are the command's flags
    (``ThumbnailOptions``: ``size``, ``mesh``, ``jobs``, ``sheet``, ``format``, ``lights``,
    ``ambient``, ``env``, ``msaa``, ``allow_outside``, ``up``, ``model``, ``camera``, ``specular``,
    ``scheduler``), or ``options=``.
    Returns a ``BatchResult``: the paths written (images, then sheets) with the findings."""
    from mtlstudio.batch.cluster import ClusterError, scheduler_address
    from mtlstudio.batch.thumbs import run_batch

    opts = _options(ThumbnailOptions, options, kwargs)
    import io

    try:
        result = run_batch(_paths(inputs), os.fspath(outdir), opts, opts.jobs,
                           scheduler=scheduler_address(opts.scheduler), progress_stream=io.StringIO())
    except ClusterError as e:
        raise MtlstudioError(str(e)) from None
    return _batch_report(result, errors, 1)


thumbnails.__signature__ = signature(ThumbnailOptions, leading=("inputs", "outdir"), extra={"errors": "warn"})
