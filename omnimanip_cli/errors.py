"""The shared error types, imported by every layer (it imports nothing of the package).

Exit codes: bad input = 2 (the message names the file and field), a stage that ran and failed = 1,
not built = 1 (the message names what is missing).
"""

from __future__ import annotations

from pathlib import Path


class ArtifactError(Exception):
    """Base class: a problem with a file of a run directory or an input file."""

    exit_code = 2

    def __init__(self, path: Path | str | None, message: str, field: str | None = None) -> None:
        self.path = Path(path) if path is not None else None
        self.field = field
        self.message = message
        where = str(self.path) if self.path is not None else "<input>"
        if field:
            where += f" [{field}]"
        super().__init__(f"{where}: {message}")


class BadInputError(ArtifactError):
    """Missing, corrupt or inconsistent input (exit code 2)."""


class UnknownVersionError(BadInputError):
    """An artifact written by a newer (or unknown) major version of the contract."""


class LockedError(ArtifactError):
    """Another live process holds the run directory."""

    def __init__(self, path: Path, pid: int) -> None:
        self.pid = pid
        super().__init__(path, f"run directory is locked by another process (pid {pid}); wait for it or stop it")


class StageFailed(Exception):
    """The stage ran and could not produce its result (exit code 1): infeasible task, no constraint passed.

    ``keep_outputs``: what the stage wrote before failing (a log of what it tried, a record of the failure)
    replaces RUN/<stage>/ all the same, so the failure can be inspected; the manifest still says failed."""

    exit_code = 1

    def __init__(self, message: str, *, keep_outputs: bool = False) -> None:
        super().__init__(message)
        self.keep_outputs = keep_outputs


class NotBuiltError(StageFailed):
    """A stage or backend whose algorithm is not built; the message names what is missing."""
