"""USD files opened first in a guarded child process: a crash inside usd-core (a C++ library: a
SIGSEGV or SIGABRT cannot be caught in-process) or a file that makes it grow without bound is one
clear error for that file, never the end of the command or the batch.

``probe(path)`` runs, in a child kept for the process (usd-core started once, not once a file)
with a memory limit (``RLIMIT_AS``, ``MTLSTUDIO_USD_MEMORY_MB``, default 4096) and a time limit a
file (``MTLSTUDIO_USD_SECONDS``, default 120): the containment check of
every layer the file pulls in (``usd.composition``), then ``Usd.Stage.Open`` and every value of
every attribute of every prim at the default time -- what mtlstudio's readers then do.  A child
that ends cleanly (even with usd-core's own errors, which the parent reports as usual) lets the
parent open the file; one that dies says how (``UsdCrash``), and the next file gets a new child.  A file is probed once per process
(by path, size and modification time).  MTL and OBJ inputs never pass here.
``MTLSTUDIO_USD_GUARD=off`` opens USD files in-process (benchmarks measure what the guard costs)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

from mtlstudio.mtl.document import display_text
from mtlstudio.mtl.resolver import limit_from_env

MEMORY_BYTES, MEMORY_PROBLEM = limit_from_env("MTLSTUDIO_USD_MEMORY_MB", 4096, 2 ** 20, 2 ** 22)
_MS, SECONDS_PROBLEM = limit_from_env("MTLSTUDIO_USD_SECONDS", 120, 1000, 86400)
SECONDS = _MS / 1000.0
#: what the child's exit status means (beside a signal)
MEMORY_EXIT = 3

_probed: dict = {}  # (real path, size, mtime, allow_outside) -> None (fine) or the UsdCrash message


class CompositionError(OSError):
    """A USD file that pulls in a layer from outside its folder (or a FIFO, a device...), or that
    usd-core cannot read safely (``UsdCrash``)."""


class UsdCrash(CompositionError):
    """usd-core died, ran out of the memory limit or of time reading a file (in the guard's child)."""


class UsdUnreadable(CompositionError):
    """usd-core could not open the file (in the guard's child: it is not opened again here, where
    no memory limit would stop a damaged file's allocations)."""

    def __init__(self, path: str, said: str):
        super().__init__(f"{display_text(path)}: cannot read the USD file ({said})")
        self.said = said


def enabled() -> bool:
    return os.environ.get("MTLSTUDIO_USD_GUARD", "on").strip().lower() not in ("off", "0", "no", "false")


def _limits() -> None:  # (in the child, before it runs)
    try:
        import resource
    except ImportError:  # (Windows: no rlimits; the time limit still holds)
        return
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # (a crash leaves no core file behind)


def _said(path: str, rc: int | None, tail: str) -> str:
    where = display_text(path)
    if rc is None:
        return f"{where}: usd-core took longer than {SECONDS:g} s to read it (MTLSTUDIO_USD_SECONDS); not read"
    if rc == MEMORY_EXIT or "MemoryError" in tail or "bad_alloc" in tail:
        return (f"{where}: usd-core needed more than {MEMORY_BYTES // 2 ** 20} MB to read it "
                "(MTLSTUDIO_USD_MEMORY_MB); not read")
    if rc < 0:
        try:
            name = signal.Signals(-rc).name
        except ValueError:
            name = f"signal {-rc}"
        return f"{where}: usd-core crashed reading it ({name}); not read"
    return f"{where}: usd-core failed reading it (exit status {rc}); not read"


def probe(path: str, *, allow_outside: bool = False) -> None:
    """Read ``path`` with usd-core in a guarded child first; raises ``UsdCrash`` if the child died."""
    if not enabled():
        return
    for problem in (MEMORY_PROBLEM, SECONDS_PROBLEM):
        if problem is not None:
            raise UsdCrash(problem)
    real = os.path.realpath(path)
    try:
        st = os.stat(real)
    except OSError:
        return  # (the reader says it is missing)
    key = (real, st.st_size, st.st_mtime_ns, allow_outside)
    if key not in _probed:
        _probed[key] = _run(path, allow_outside)
    found = _probed[key]
    if isinstance(found, tuple):
        raise UsdUnreadable(path, found[1])
    if found is not None:
        raise UsdCrash(found)


class _Server:
    """The guard's child, started once per process and kept (usd-core is imported once, not once a
    file); a child that died is started again for the next file."""

    proc = None
    err = None

    @classmethod
    def ask(cls, path: str, allow_outside: bool):
        import select

        if cls.proc is None or cls.proc.poll() is not None:
            env = dict(os.environ)
            env.pop("PYTHONFAULTHANDLER", None)  # (a crash is said in one line here, not a C traceback)
            kw = {"preexec_fn": _limits} if os.name == "posix" else {}
            import tempfile

            cls.err = tempfile.TemporaryFile()  # (usd-core's warnings: a pipe could fill and stall the child)
            child = "from mtlstudio.usd.composition import serve; serve()"
            cls.proc = subprocess.Popen([sys.executable, "-c", child], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=cls.err, env=env, **kw)
        proc = cls.proc
        try:
            proc.stdin.write(f"{'1' if allow_outside else '0'}{os.path.abspath(path)}\n".encode("utf-8",
                                                                                           "surrogateescape"))
            proc.stdin.flush()
            _meanwhile()
            ready = select.select([proc.stdout], [], [], SECONDS)[0] if os.name == "posix" else [proc.stdout]
            line = proc.stdout.readline() if ready else None
        except (BrokenPipeError, OSError):
            line = b""
        if line == b"ok\n":
            return None
        if line and line.startswith(b"err "):
            return ("unreadable", line[4:].decode("utf-8", "replace").strip())
        if line is None:  # (no answer in time: the child is stopped; the next file starts another)
            proc.kill()
            proc.wait()
            cls.proc = None
            return _said(path, None, "")
        rc = proc.wait()
        cls.err.seek(max(0, cls.err.seek(0, 2) - 2000))
        tail = cls.err.read().decode("utf-8", "replace")
        cls.proc = None
        return _said(path, rc if rc != 0 else 1, tail)


def _meanwhile() -> None:
    """While the child reads: usd-core loaded here too (the reader needs it next), at the same time."""
    import importlib

    for name in ("pxr.Sdf", "pxr.Usd", "pxr.UsdGeom", "pxr.UsdShade"):
        importlib.import_module(name)


def _run(path: str, allow_outside: bool):
    """None (read safely), a ``UsdCrash`` message, or ``("unreadable", usd-core's message)``."""
    if "\n" in path or "\r" in path:  # (one request a line)
        return f"{display_text(path)}: a line break in the file's name; not read"
    return _Server.ask(path, allow_outside)


_delegate = None  # (UsdUtils.CoalescingDiagnosticDelegate: usd-core's warnings kept, not printed)


def quiet() -> None:
    """From now on usd-core's warnings and coding errors in this process are kept for ``said``
    instead of reaching the terminal with their C++ function, line and build path (U15)."""
    global _delegate
    if _delegate is None:
        from pxr import UsdUtils

        _delegate = UsdUtils.CoalescingDiagnosticDelegate()


def said() -> str | None:
    """What usd-core said since the last call, as one line (its first message and how many more),
    or None."""
    if _delegate is None:
        return None
    found = [" ".join(str(d.commentary).split()) for d in _delegate.TakeUncoalescedDiagnostics()]
    found = [f for f in dict.fromkeys(found) if f]
    if not found:
        return None
    more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
    return f"usd-core: {display_text(found[0])[:300]}{more}"
