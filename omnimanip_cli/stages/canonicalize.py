"""Stage `canonicalize`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class CanonicalizeStage(UnbuiltStage):
    name = "canonicalize"
    requires = ("segment", "mesh")
    sections = ("canonicalize",)
    missing = "canonical frames, extents and symmetry per object (geometric/oracle backends)"


STAGE = CanonicalizeStage()
