"""What a USD file pulls in, checked before usd-core opens it: every sublayer, reference and
payload a regular file inside the input's folder (unless allowed)."""

from __future__ import annotations

import os

import sys

from mtlstudio.kinds import is_package
from mtlstudio.mtl.document import display_text
from mtlstudio.usd.guard import MEMORY_EXIT, CompositionError, probe, quiet, said

__all__ = ["CompositionError", "check_composition", "check_layers", "serve"]


def check_composition(usd_path: str, *, allow_outside: bool = False) -> None:
    """What every reader of a USD file does first: the file read in a guarded child process
    (``usd.guard.probe``: a crash inside usd-core is a ``UsdCrash`` for this file, not the end of
    the process), then ``check_layers`` here."""
    probe(usd_path, allow_outside=allow_outside)
    quiet()  # (usd-core's own warnings: kept for the reader to say, not printed raw)
    said()  # (what an earlier file made it say is that file's)
    check_layers(usd_path, allow_outside=allow_outside)


def check_layers(usd_path: str, *, allow_outside: bool = False) -> None:
    """Open the layer and, one by one, every layer it pulls in (sublayers, references, payloads),
    each only after it is found to be a regular file inside the input's folder (unless
    ``allow_outside``): nothing outside is composed, copied or even read, and a FIFO cannot hang
    the read.  Raises ``CompositionError`` naming the first layer that is not."""
    import stat

    from pxr import Sdf

    root = os.path.realpath(os.path.dirname(os.path.abspath(usd_path)))
    todo, seen = [os.path.abspath(usd_path)], set()
    while todo:
        path = todo.pop()
        real = os.path.realpath(path)
        if real in seen:
            continue
        seen.add(real)
        if not allow_outside and not (real == root or real.startswith(root + os.sep)):
            raise CompositionError(f"{display_text(usd_path)}: it pulls in {display_text(path)}, outside its folder; "
                                   "not read (--allow-outside reads it)")
        try:
            regular = stat.S_ISREG(os.stat(real).st_mode)
        except OSError:
            continue  # a layer that does not exist: USD reports it (and composes without it)
        if not regular:
            raise CompositionError(f"{display_text(usd_path)}: it pulls in {display_text(path)}, which is not a "
                                   "regular file; not read")
        if is_package(real):  # (a package's own layers lie inside it; what they name by absolute path does not)
            todo += _absolute_refs(real)
            continue
        layer = Sdf.Layer.FindOrOpen(real)
        if layer is None:
            continue
        clips, templates = _clip_assets(layer, real)
        for ref in [*layer.GetExternalReferences(), *clips]:
            if ref and "://" not in ref:
                todo.append(ref if os.path.isabs(ref) else os.path.join(os.path.dirname(real), ref))
        for folder in templates:  # (a template's files are found when values are read: its folder must be inside)
            where = os.path.realpath(os.path.join(os.path.dirname(real), folder))
            if not allow_outside and not (where == root or where.startswith(root + os.sep)):
                raise CompositionError(f"{display_text(usd_path)}: its value clips are read from {display_text(where)}, "
                                       "outside its folder; not read (--allow-outside reads it)")


def _clip_assets(layer, real: str) -> list[str]:
    """``(files, template folders)`` a layer's value clips name (``clips``: each set's
    ``assetPaths`` and ``manifestAssetPath``; the folder of its ``templateAssetPath``): usd-core
    opens them as values are read, so they are checked as any layer is.  Only a layer that
    mentions clips is walked."""
    from pxr import Sdf

    with open(real, "rb") as f:
        if b"clip" not in f.read():
            return [], []
    out: list = []
    templates: list = []

    def visit(path):
        spec = layer.GetObjectAtPath(path)
        if not isinstance(spec, Sdf.PrimSpec) or not spec.HasInfo("clips"):
            return
        for clip_set in dict(spec.GetInfo("clips")).values():
            clip_set = dict(clip_set) if hasattr(clip_set, "keys") else {}
            for asset in list(clip_set.get("assetPaths") or []) + [clip_set.get("manifestAssetPath")]:
                if asset is not None and getattr(asset, "path", asset):
                    out.append(str(getattr(asset, "path", asset)))
            template = clip_set.get("templateAssetPath")
            if template:
                templates.append(os.path.dirname(str(template)) or ".")

    layer.Traverse(Sdf.Path.absoluteRootPath, visit)
    return out, templates


def _absolute_refs(package: str) -> list[str]:
    """The files a usdz package's own layers name by absolute path (sublayers, references,
    payloads): outside the package, so checked as any layer is (a relative name resolves inside it)."""
    import zipfile

    from pxr import Sdf

    try:
        with zipfile.ZipFile(package) as zf:
            members = [n for n in zf.namelist() if n.lower().endswith((".usd", ".usda", ".usdc"))]
    except (OSError, zipfile.BadZipFile, ValueError):
        return []  # (usd-core reports a broken package)
    out = []
    for member in members:
        layer = Sdf.Layer.FindOrOpen(f"{package}[{member}]")
        for ref in (layer.GetExternalReferences() if layer is not None else ()):
            if ref and "://" not in ref and (os.path.isabs(ref) or ref[:1] in ("/", "\\")):
                out.append(ref)
    return out


def serve() -> None:
    """The guard's child (``usd.guard``): for each request line (allow-outside flag, path), containment, then the
    stage and every value in it (``probe``); ``ok`` when usd-core came through."""
    try:
        from pxr import Usd
    except (ImportError, MemoryError):  # (usd-core could not even load within the memory limit)
        sys.exit(MEMORY_EXIT)
    from mtlstudio.usd.package import usd_message

    for raw in sys.stdin.buffer:
        request = raw.rstrip(b"\n").decode("utf-8", "surrogateescape")
        allow_outside, path = request[:1] == "1", request[1:]
        answer = b"ok\n"
        try:
            check_layers(path, allow_outside=allow_outside)
            stage = Usd.Stage.Open(path, Usd.Stage.LoadAll)
        except MemoryError:
            sys.exit(MEMORY_EXIT)
        except CompositionError:  # (the parent's own check says it)
            stage = None
        except Exception as e:  # usd-core cannot open it: said here, not tried again in the parent
            stage = None
            answer = b"err " + " ".join(usd_message(e).split()).encode("utf-8", "replace") + b"\n"
        try:
            for prim in (stage.TraverseAll() if stage is not None else ()):
                for attr in prim.GetAttributes():
                    attr.Get()
        except MemoryError:
            sys.exit(MEMORY_EXIT)
        except Exception:  # (a value usd-core cannot give: the reader that asks for it says so)
            pass
        del stage
        sys.stdout.buffer.write(answer)
        sys.stdout.buffer.flush()
