"""Stage `rrc`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class RRCStage(UnbuiltStage):
    name = "rrc"
    requires = ("segment", "mesh", "canonicalize", "primitives")
    sections = ("rrc", "reasoner")
    missing = "the Resample-Render-Check loop of Algorithm 1 (paper Sec. 3.3)"


STAGE = RRCStage()
