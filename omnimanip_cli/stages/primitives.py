"""Stage `primitives`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class PrimitivesStage(UnbuiltStage):
    name = "primitives"
    requires = ("observation", "segment", "mesh", "canonicalize")
    sections = ("primitives", "reasoner")
    missing = "interaction point grounding, direction captioning and scoring, constraint generation (paper Sec. 3.2)"


STAGE = PrimitivesStage()
