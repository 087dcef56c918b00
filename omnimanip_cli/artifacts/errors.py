"""Errors of the artifact layer. Each names the file and, where it applies, the field at fault."""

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
