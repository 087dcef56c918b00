"""Stage `solve`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class SolveStage(UnbuiltStage):
    name = "solve"
    requires = ("segment", "mesh", "canonicalize", "primitives", "rrc")
    sections = ("solve",)
    missing = "grasp sampling, end-effector pose optimisation (L_C + L_collision + L_path) and trajectory QP"


STAGE = SolveStage()
