"""The stage interface. A stage reads artifacts, calls domain code, writes artifacts; nothing more.

Every stage implements two methods: ``run`` (write its outputs into ``ctx.out``, a staging folder
the runner swaps into place only on success) and ``log`` (log its artifacts to rerun).
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.backends import reads_sim
from omnimanip_cli.config import RunConfig
from omnimanip_cli.environment.protocol import Environment
from omnimanip_cli.viz.recorder import Recorder


@dataclass
class StageContext:
    run: RunDir
    config: RunConfig
    out: Path  # staging folder; becomes RUN/<stage>/ when run() returns
    progress: Callable[[str], None] = field(default=lambda msg: None)
    # the environment execute runs in, when the caller brings one (execute.backend=python)
    environment: Callable[[], Environment] | None = None


class Stage(abc.ABC):
    name: ClassVar[str]
    requires: ClassVar[tuple[str, ...]]  # "observation", "sim" or earlier stage names whose folders it reads
    sections: ClassVar[tuple[str, ...]]  # config sections whose values make the params hash

    def backend(self, config: RunConfig) -> str:
        """The backend this configuration selects (recorded in the manifest)."""
        section = getattr(config, self.name, None)
        return str(getattr(section, "backend", "default"))

    def reads(self, config: RunConfig) -> tuple[str, ...]:
        """The folders whose hashes are this stage's inputs: ``requires``, plus RUN/sim/ when the chosen
        backend registered as reading it (``register(..., reads_sim=True)``)."""
        extra = ("sim",) if reads_sim(self.name, self.backend(config)) and "sim" not in self.requires else ()
        return (*self.requires, *extra)

    @abc.abstractmethod
    def run(self, ctx: StageContext) -> None:
        """Compute the stage and write its artifacts under ``ctx.out``."""

    @abc.abstractmethod
    def log(self, run: RunDir, rec: Recorder) -> None:
        """Log this stage's artifacts (already in RUN/<stage>/) under ``/<stage>/...``."""
