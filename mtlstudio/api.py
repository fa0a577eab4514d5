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
from collections.abc import Iterable, Iterator

from mtlstudio.fileio import write_atomic
from mtlstudio.mtl.diagnostics import Diagnostic
from mtlstudio.mtl.document import Document, Material, display_text, parse

PathLike = str | os.PathLike


class MtlstudioError(Exception):
    """An input mtlstudio cannot use; the message says which and why."""


class BatchError(MtlstudioError):
    """Some inputs of a batch failed (``errors="raise"``); ``failures`` holds their messages and
    ``written`` the paths that were written all the same."""

    def __init__(self, failures: list[str], written: list[str]):
        super().__init__(f"{len(failures)} input(s) failed:\n" + "\n".join(failures))
        self.failures, self.written = failures, written


class MtlstudioWarning(UserWarning):
    """Something worth knowing about an input that did not stop the work (a missing texture...)."""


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
    """The diagnostics of an MTL file (its text and its texture look-ups), or of a USD file
    (usd-core's validators); each with ``path``, ``line``, ``col``, ``severity``, ``code``,
    ``message``.  Raises ``OSError`` when the file cannot be read."""
    from dataclasses import replace

    path = os.fspath(path)
    from mtlstudio.batch.convert import is_usd

    if is_usd(path):
        from mtlstudio.usd.package import validate

        if not os.path.isfile(path):
            raise FileNotFoundError(path)
        return [Diagnostic("error", "usd-validation", p, 1, 1, path) for p in validate(path)]
    from mtlstudio.mtl.check import check_file

    _, diags = check_file(path, allow_outside=allow_outside)
    return [replace(d, path=path) for d in diags]


def find_material(doc: Document, name: str | None, where: str) -> Material:
    """The named material (the first of the library without a name); ``MtlstudioError`` if none."""
    if not doc.materials:
        raise MtlstudioError(f"{where}: the file defines no material")
    if name is None:
        return doc.materials[0]
    try:
        return doc.material(name)
    except KeyError:
        names = ", ".join(m.display_name for m in doc.materials)
        raise MtlstudioError(f"{where}: no material named '{display_text(name)}' (materials: {names})") from None


def _lights(lights) -> tuple:
    from mtlstudio.preview.scene import DEFAULT_LIGHTS, Light, parse_light

    out = tuple(lt if isinstance(lt, Light) else parse_light(lt) for lt in (lights or ()))
    return out or DEFAULT_LIGHTS


def render(path: PathLike, material: str | None = None, *, size: int = 512, mesh: str = "sphere",
           lights: Iterable = (), ambient=None, camera=(0.0, 0.0, 3.0), fov: float = 45.0,
           scale=(1.0, 1.0, 1.0), shading: str = "phong", model: str = "blinn-phong",
           energy_normalized: bool = False, msaa: int = 1, filter: str = "trilinear", reference: bool = False,
           allow_outside: bool = False, convention: str = "auto"):
    """Render one material of an MTL file (the first without ``material``) with the Blinn-Phong
    preview, as ``mtlstudio render`` does; ``model="usdpreviewsurface"``: as the exported USD
    looks (the UsdPreviewSurface preview, through the USD export's mapping).

    Returns a float32 (size, size, 4) numpy array: linear, premultiplied RGBA, row 0 at the top.
    ``lights``: ``--light`` specs (``"point:2,2,2:1,1,1"``) or ``Light`` objects (default: the
    studio rig); ``mesh``: sphere, cube, plane or an OBJ path; ``reference``: the float64 renderer
    instead of OpenGL.  Warnings (a missing texture, a clamped value) are ``MtlstudioWarning``
    warnings; errors in the MTL are warnings too, and the readable statements are used.
    Raises ``MtlstudioError`` (no such material, a bad argument) or ``OSError``.
    """
    import numpy as np

    from mtlstudio.geometry.model import get_mesh
    from mtlstudio.mtl.check import check_file
    from mtlstudio.preview.pipeline import render_material
    from mtlstudio.preview.scene import DEFAULT_AMBIENT, Camera, Scene, Settings, SpecError

    path = os.fspath(path)
    where = display_text(path)
    if not 1 <= size <= 16384:
        raise MtlstudioError(f"size must be 1..16384, got {size}")
    try:
        scene = Scene(_lights(lights), tuple(ambient) if ambient is not None else DEFAULT_AMBIENT,
                      Camera(tuple(camera), (0.0, 0.0, 0.0), float(fov)))
    except SpecError as e:
        raise MtlstudioError(str(e)) from None
    doc, diags = check_file(path, allow_outside=allow_outside)
    for d in diags:
        if d.is_error:
            _warn(d.format(where))
    mat = find_material(doc, material, where)
    settings = Settings(size=size, shading=shading, model=model, msaa=msaa, energy_normalized=energy_normalized,
                        scale=tuple(scale), filtering=filter)
    from mtlstudio.usd.look import render_surface_of

    draw = render_surface_of if model == "usdpreviewsurface" else render_material
    image, notes = draw(mat, os.path.dirname(os.path.abspath(path)), get_mesh(os.fspath(mesh)), scene, settings,
                        reference=reference, allow_outside=allow_outside, convention=convention)
    for n in notes:
        _warn(f"{where}: material '{mat.display_name}': {n}")
    return np.ascontiguousarray(image, np.float32)


def _batch_report(messages: list[str], failures: list[str], written: list[str], errors: str,
                  depth: int) -> list[str]:
    for m in messages:
        if ": note: " not in m:  # (what customData keeps: the command line lists it)
            _warn(m, depth)
    if failures and errors == "raise":
        raise BatchError(failures, written)
    for f in failures:
        _warn(f, depth)
    return written


def to_usd(inputs, outdir: PathLike, *, format: str = "usda", jobs: int | None = None, force: bool = False,
           roughness: str | None = None, allow_outside: bool = False, textures: str = "reference",
           errors: str = "warn", convention: str = "auto", scheduler: str | None = None) -> list[str]:
    """Convert MTL libraries and OBJ assets (files, folders, globs) to USD, as ``mtlstudio convert``
    does: ``outdir/<input stem>.<format>`` for each (usda, usdc or usdz).  USD inputs come back as
    MTL (see ``from_usd``); ``jobs``: processes (default: chosen from the batch).  Returns the paths
    written; inputs that failed are warnings, or one ``BatchError`` at the end with
    ``errors="raise"``.  ``textures="copy"`` copies the textures into ``outdir/<stem>_textures/``
    so that ``outdir`` can be moved on its own (``"reference"``: named where they lie).
    ``convention``: how the maps are meant, ``"spec"``, ``"blender"`` or ``"auto"`` (the file's
    header); ``roughness``: the Ns formula (None: beckmann, blender's for a Blender file).
    ``scheduler``: run on a Dask cluster (``"tcp://host:8786"``, or ``"local:N"`` for N local
    worker processes; needs ``mtlstudio[distributed]``), as ``--scheduler`` does."""
    return _to_usd(inputs, outdir, format=format, jobs=jobs, force=force, roughness=roughness,
                   allow_outside=allow_outside, textures=textures, errors=errors, convention=convention,
                   scheduler=scheduler)


def _to_usd(inputs, outdir, *, format="usda", jobs=None, force=False, roughness=None, allow_outside=False,
            textures="reference", errors="warn", convention="auto", scheduler=None) -> list[str]:
    from mtlstudio.batch import convert
    from mtlstudio.batch.inputs import expand_inputs

    if format not in convert.FORMATS:
        raise MtlstudioError(f"format must be one of {', '.join(convert.FORMATS)}, got {format!r}")
    from mtlstudio.mtl.semantics import CONVENTIONS

    if convention not in CONVENTIONS:
        raise MtlstudioError(f"convention must be one of {', '.join(CONVENTIONS)}, got {convention!r}")
    if textures not in convert.TEXTURE_MODES:
        raise MtlstudioError(f"textures must be one of {', '.join(convert.TEXTURE_MODES)}, got {textures!r}")
    outdir = os.fspath(outdir)
    files, missing = expand_inputs(_paths(inputs))
    os.makedirs(outdir, exist_ok=True)
    tasks, problems, notes = convert.plan(files, outdir, fmt=format, force=force, roughness=roughness,
                                          allow_outside=allow_outside, textures=textures, convention=convention)
    from mtlstudio.batch.cluster import ClusterError

    try:
        results = convert.run(tasks, jobs or convert.default_jobs([t.source for t in tasks]), scheduler=scheduler)
    except ClusterError as e:
        raise MtlstudioError(str(e)) from None
    messages = notes + [m for r in results if r.ok for m in r.messages]
    failures = [f"{display_text(m)}: error: no such file, folder or match" for m in missing] + problems + \
        [m for r in results if not r.ok for m in r.messages if ": error: " in m]
    return _batch_report(messages, failures, [r.task.out for r in results if r.ok or r.wrote], errors, 2)


def from_usd(inputs, outdir: PathLike, *, roughness: str = "beckmann", force: bool = False, jobs: int | None = None,
             errors: str = "warn", scheduler: str | None = None) -> list[str]:
    """UsdPreviewSurface materials of USD files (usda, usdc, usdz) back to MTL libraries:
    ``outdir/<input stem>.mtl`` for each.  Returns the MTL paths written."""
    from mtlstudio.batch.convert import is_usd

    paths = _paths(inputs)
    not_usd = [p for p in paths if not is_usd(p)]
    if not_usd:
        raise MtlstudioError(f"not a USD file: {', '.join(not_usd)} (to_usd converts MTL and OBJ)")
    return _to_usd(paths, outdir, roughness=roughness, force=force, jobs=jobs, errors=errors, scheduler=scheduler)


def thumbnails(inputs, outdir: PathLike, *, size: int = 256, sheet: bool = False, mesh: str = "sphere",
               format: str = "png", lights: Iterable = (), ambient=None, msaa: int = 1, jobs: int | None = None,
               allow_outside: bool = False, errors: str = "warn", scheduler: str | None = None,
               model: str = "blinn-phong") -> list[str]:
    """Thumbnails as ``mtlstudio thumbs`` makes them: ``outdir/<library>/<material>.<format>`` for
    each material of an MTL, ``outdir/<model>.<format>`` for each OBJ, and with ``sheet`` a contact
    sheet ``outdir/<library>.<format>``.  Returns the paths written (images, then sheets).
    ``scheduler``: run on a Dask cluster, as for ``to_usd``."""
    import io

    from mtlstudio.batch.jobs import Options
    from mtlstudio.batch.thumbs import FORMATS, run_batch
    from mtlstudio.preview.scene import DEFAULT_AMBIENT

    if format not in FORMATS:
        raise MtlstudioError(f"format must be one of {', '.join(FORMATS)}, got {format!r}")
    if not 8 <= size <= 8192:
        raise MtlstudioError(f"size must be 8..8192, got {size}")
    user_lights = tuple(lights or ())
    opts = Options(size=size, mesh=mesh if mesh in ("sphere", "cube", "plane") else os.path.abspath(mesh),
                   fmt=format, sheet=sheet, lights=_lights(user_lights) if user_lights else (),
                   ambient=tuple(ambient) if ambient is not None else DEFAULT_AMBIENT, msaa=msaa,
                   allow_outside=allow_outside, model=model)
    written: list[str] = []
    err = io.StringIO()
    from mtlstudio.batch.cluster import ClusterError

    try:
        run_batch(_paths(inputs), os.fspath(outdir), opts, jobs, out=io.StringIO(), err=err, written=written,
                  scheduler=scheduler)
    except ClusterError as e:
        raise MtlstudioError(str(e)) from None
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
    failures = [ln for ln in lines if ": error: " in ln]
    return _batch_report([ln for ln in lines if ln not in failures], failures, written, errors, 1)
