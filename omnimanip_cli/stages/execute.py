"""Stage `execute`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class ExecuteStage(UnbuiltStage):
    name = "execute"
    requires = ("observation", "sim", "segment", "mesh", "canonicalize", "rrc", "solve")
    sections = ("execute",)
    missing = "closed-loop execution with 6D pose tracking in the simulated world"


STAGE = ExecuteStage()
