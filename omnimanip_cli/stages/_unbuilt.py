"""A stage whose algorithm is not built yet: it fails clearly instead of writing fake output."""

from __future__ import annotations

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.errors import NotBuiltError
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.viz.recorder import Recorder


class UnbuiltStage(Stage):
    missing: str = ""

    def run(self, ctx: StageContext) -> None:
        raise NotBuiltError(f"stage {self.name!r} is not built yet: {self.missing}")

    def log(self, run: RunDir, rec: Recorder) -> None:
        return None
