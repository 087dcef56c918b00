"""Stage `segment`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class SegmentStage(UnbuiltStage):
    name = "segment"
    requires = ("observation",)
    sections = ("segment", "reasoner")
    missing = "object marking (geometric/oracle/grounded_sam backends) and task decomposition by the reasoner"


STAGE = SegmentStage()
