"""A conversion batch: MTL libraries and OBJ assets to USD (usda, usdc, usdz), USD back to MTL.

``plan`` names every output (``OUTDIR/<input stem>.<format>``, ``.mtl`` for USD inputs; stems
that collide get ``-2``, ``-3``... and a note saying which input became which output);
``run`` converts them here or in worker processes, one input per task, and a bad input fails only
its own task.  The command line (``cli/convert.py``) and the Python API (``mtlstudio.to_usd``,
``mtlstudio.from_usd``) are both this.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from mtlstudio.fileio import next_free, remove_leftovers, safe_name
from mtlstudio.mtl.document import display_text

USD_EXTENSIONS = (".usd", ".usda", ".usdc", ".usdz")
FORMATS = ("usda", "usdc", "usdz")
TEXTURE_MODES = ("reference", "copy")


@dataclass(frozen=True)
class Task:
    source: str
    out: str
    fmt: str = "usda"
    roughness: str | None = None  # None: beckmann (blender's formula for a Blender file)
    allow_outside: bool = False
    textures: str = "reference"
    force: bool = False
    convention: str = "auto"  # how the maps are meant: auto, spec, blender


@dataclass
class Result:
    task: Task
    ok: bool
    messages: list = field(default_factory=list)  # "path: warning: ..." / "path: error: ..." lines
    wrote: bool = False  # the output was written although the input had errors (ok is False)


def is_usd(path: str) -> bool:
    return path.lower().endswith(USD_EXTENSIONS)


def plan(files: list[str], outdir: str, *, fmt: str = "usda", force: bool = False, roughness: str | None = None,
         allow_outside: bool = False, textures: str = "reference",
         convention: str = "auto") -> tuple[list[Task], list[str], list[str]]:
    """``(tasks, errors, notes)``: a task per input; an existing output without ``force`` is an error."""
    tasks, errors, notes, taken = [], [], [], {}
    for f in files:
        base = safe_name(os.path.splitext(os.path.basename(f))[0])
        name = next_free(base, taken)
        if name != base:
            notes.append(f"{display_text(f)}: written as '{name}' ('{base}' is taken by "
                         f"{display_text(taken[base.lower()])})")
        taken[name.lower()] = f
        out = os.path.join(outdir, f"{name}.{'mtl' if is_usd(f) else fmt}")  # USD comes back as MTL
        if os.path.exists(out) and not force:
            errors.append(f"{display_text(out)}: error: exists (use --force to overwrite)")
            continue
        tasks.append(Task(f, out, fmt, roughness, allow_outside, textures, force, convention))
    return tasks, errors, notes


def _message(e: Exception) -> str:
    from mtlstudio.usd.package import usd_message

    return usd_message(e)


def _from_usd(task: Task) -> Result:
    from mtlstudio.usd.importer import usd_to_mtl

    where = display_text(task.source)
    try:
        warnings = usd_to_mtl(task.source, task.out, roughness=task.roughness or "beckmann",
                              allow_outside=task.allow_outside)
    except Exception as e:  # a file USD cannot open
        return Result(task, False, [f"{where}: error: {_message(e)}"])
    return Result(task, True, [f"{where}: warning: {w}" for w in warnings])


def _writer(task: Task):
    """``(write(target) -> Report, errors, None)``, or ``(None, [], Result)`` for an MTL that cannot be
    converted at all; ``errors``: what is wrong in an MTL that is converted all the same (its other
    statements)."""
    from mtlstudio.mtl.check import check_file
    from mtlstudio.mtl.resolver import FileResolver
    from mtlstudio.usd.export import convert_document, convert_obj

    path, usdz = task.source, task.fmt == "usdz"
    # validated as written, in memory; a usdz once packaged (its package rules)
    check = not usdz
    if path.lower().endswith(".obj"):
        return (lambda target: convert_obj(path, target, roughness=task.roughness, allow_outside=task.allow_outside,
                                           usdz=usdz, textures=task.textures, force=task.force,
                                           convention=task.convention, check=check)), [], None
    where = display_text(path)
    try:
        doc, diags = check_file(path, allow_outside=task.allow_outside)
    except OSError as e:
        return None, [], Result(task, False, [f"{where}:1:1: error: cannot read the file: {e.strerror or e}"])
    errors = [d.format(where) for d in diags if d.is_error]
    if doc.binary_at is not None:
        return None, [], Result(task, False, errors)
    if not doc.materials:
        return None, [], Result(task, False, errors + [f"{where}: error: the file defines no material"])
    resolver = FileResolver(os.path.dirname(os.path.abspath(path)), allow_outside=task.allow_outside)
    return (lambda target: convert_document(doc, path, target, resolver=resolver, roughness=task.roughness,
                                            usdz=usdz, textures=task.textures, force=task.force,
                                            convention=task.convention, check=check)), errors, None


def convert_one(task: Task) -> Result:
    """Convert one input (here or in a worker process)."""
    if is_usd(task.source):
        return _from_usd(task)
    from mtlstudio.usd.package import package_usdz, validate

    if task.source.lower().endswith(".obj"):
        from mtlstudio.geometry.obj_model import ObjError  # (numpy: not for a library alone)
    else:
        ObjError = ()  # noqa: N806 - an except clause that catches nothing

    where = display_text(task.source)
    write, errors, failed = _writer(task)
    if failed is not None:
        return failed
    try:
        if task.fmt == "usdz":
            import tempfile

            with tempfile.TemporaryDirectory(prefix=_scratch_prefix(task.out),
                                             dir=os.path.dirname(os.path.abspath(task.out))) as tmp:
                staged = os.path.join(tmp, os.path.splitext(os.path.basename(task.out))[0] + ".usdc")
                report = write(staged)
                package_usdz(staged, task.out)
        else:
            report = write(task.out)
        problems = report.problems if report.problems is not None else validate(task.out, ours=True)
    except ObjError as e:
        return Result(task, False, [f"{where}:{e.line}:{e.col}: error: {e.message}"])
    except OSError as e:
        return Result(task, False, [f"{where}: error: {e}"])
    except Exception as e:  # USD raises Tf errors of many kinds
        return Result(task, False, [f"{where}: error: {_message(e)}"])
    msgs = [f"{where}: warning: {w}" for w in report.warnings]
    kept = {k: v for k, v in report.kept.items() if v}
    if kept:
        msgs.append(f"{where}: note: kept in customData (UsdPreviewSurface has no input for them): " + "; ".join(
            f"{m}: {', '.join(v)}" for m, v in kept.items()))
    if problems:
        return Result(task, False, msgs + [f"{display_text(task.out)}: error: {p} [usd-validation]" for p in problems])
    if errors:  # written, from the statements that could be read; the input still counts as failed
        return Result(task, False, errors + msgs, wrote=True)
    return Result(task, True, msgs)


def default_jobs(files: list[str]) -> int:
    """The processes for a batch of these inputs (see ``inputs.default_jobs``): a conversion costs
    about 10 ms plus 60 ms per MB of input (corpus assets, usdc, this machine)."""
    from mtlstudio.batch.inputs import default_jobs as choose

    return choose(files, seconds_per_item=0.010, seconds_per_mb=0.060)


def _scratch_prefix(out: str) -> str:
    """The name start of the folder a usdz is staged in (``.<output name>.staging-``)."""
    return "." + os.path.basename(out) + ".staging-"


def run(tasks: list[Task], jobs: int = 1, progress=None, *, scheduler: str | None = None) -> list[Result]:
    """Every task, in order: here, in ``jobs`` worker processes (never more than the tasks), or on
    the Dask cluster at ``scheduler`` (``batch.cluster``; raises ``ClusterError``).  Interrupted
    (Ctrl-C), it stops the workers and removes what they left half-written."""
    try:
        if scheduler is not None:
            return _run_on_cluster(tasks, scheduler, progress)
        return _run(tasks, jobs, progress)
    except BaseException:
        remove_leftovers(t.out for t in tasks)
        raise


def _failed(task: Task, message: str) -> Result:
    return Result(task, False, [f"{display_text(task.source)}: error: {message}"])


def _run_on_cluster(tasks: list[Task], scheduler: str, progress) -> list[Result]:
    from mtlstudio.batch import cluster

    return cluster.run_batch(scheduler, convert_one, tasks, inputs=[t.source for t in tasks],
                             outdir=os.path.dirname(os.path.abspath(tasks[0].out)) if tasks else ".",
                             outputs=[t.out for t in tasks], failed=_failed,
                             on_result=None if progress is None else
                             lambda r: progress.step(os.path.basename(r.task.out)))


def _run(tasks: list[Task], jobs: int, progress) -> list[Result]:
    results = []
    if jobs > 1 and len(tasks) > 1:
        import multiprocessing as mp

        from mtlstudio.batch.inputs import become_worker

        with mp.get_context("spawn").Pool(min(jobs, len(tasks)), initializer=become_worker) as pool:
            for res in pool.imap(convert_one, tasks):
                results.append(res)
                if progress is not None:
                    progress.step(os.path.basename(res.task.out))
        return results
    for t in tasks:
        results.append(convert_one(t))
        if progress is not None:
            progress.step(os.path.basename(t.out))
    return results
