"""What a batch says, as data: ``Diagnostic`` objects in the order they were found, each echoed to a
stream as it comes (the command line prints them; the API keeps them), and the ``BatchResult`` a
batch returns."""

from __future__ import annotations

from mtlstudio.mtl import diagnostics as dg
from mtlstudio.mtl.diagnostics import Diagnostic
from mtlstudio.mtl.document import display_text


class Report:
    """The findings of a batch; with ``stream``, each is printed there as it is added (as
    ``path:line:col: severity: message [code]``, or ``path: severity: message`` about a whole file)."""

    def __init__(self, stream=None):
        self.items: list[Diagnostic] = []
        self.stream = stream

    def add(self, d: Diagnostic) -> Diagnostic:
        self.items.append(d)
        if self.stream is not None:
            print(d.format(display_text(d.path)), file=self.stream)
        return d

    def say(self, line: str) -> None:
        """A line for the reader only (``x.mtl: skipped``): printed, not kept."""
        if self.stream is not None:
            print(line, file=self.stream)

    def error(self, path: str, message: str, line: int = 0, col: int = 0, code: str = "") -> Diagnostic:
        return self.add(Diagnostic(dg.ERROR, code, message, line, col, path))

    def warning(self, path: str, message: str, code: str = "") -> Diagnostic:
        return self.add(Diagnostic(dg.WARNING, code, message, 0, 0, path))

    def note(self, path: str, message: str, code: str = "") -> Diagnostic:
        return self.add(Diagnostic(dg.NOTE, code, message, 0, 0, path))


class BatchResult(list):
    """The paths a batch wrote (it is that list), with what it found: ``failures`` (the errors,
    each a ``Diagnostic`` with ``path``, ``line``, ``col``, ``code``, ``message``), ``warnings`` and
    ``notes`` (what a conversion kept or chose); ``failed``: how many inputs failed."""

    def __init__(self, written, diagnostics, failed: int, made: int | None = None):
        super().__init__(written)
        self.diagnostics = list(diagnostics)
        self.failed = failed
        self.made = len(self) if made is None else made  # the images / files the summary counts

    @property
    def written(self) -> list[str]:
        return list(self)

    @property
    def failures(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == dg.ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == dg.WARNING]

    @property
    def notes(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == dg.NOTE]

    @property
    def status(self) -> int:
        """The command line's exit status: 1 when an input failed."""
        return 1 if self.failed else 0
