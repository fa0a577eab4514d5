"""What goes wrong, for every layer that reports to a user: the API raises these, the command line
prints them as one line each.  Plain exceptions, importable from anywhere (nothing here imports the
rest of the package)."""

from __future__ import annotations


class MtlstudioError(Exception):
    """An input mtlstudio cannot use, or an option it cannot take; the message says which and why."""


class BatchError(MtlstudioError):
    """Some inputs of a batch failed (``errors="raise"``): ``failures`` holds their ``Diagnostic`` objects
    (each with ``path``, ``line``, ``col``, ``code``, ``message``) and ``written`` the paths that were
    written all the same."""

    def __init__(self, failures: list, written: list[str]):
        lines = [f.format(f.path) if hasattr(f, "format") else str(f) for f in failures]
        super().__init__(f"{len(failures)} problem(s) failed the batch:\n" + "\n".join(lines))
        self.failures, self.written = failures, written


class MtlstudioWarning(UserWarning):
    """Something worth knowing about an input that did not stop the work (a missing texture...)."""
