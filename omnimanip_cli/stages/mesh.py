"""Stage `mesh`: not built yet (see the issue tracker); it fails with a clear message."""

from __future__ import annotations

from omnimanip_cli.stages._unbuilt import UnbuiltStage


class MeshStage(UnbuiltStage):
    name = "mesh"
    requires = ("observation", "segment")
    sections = ("mesh",)
    missing = "per-object mesh reconstruction (completion/oracle/triposr backends)"


STAGE = MeshStage()
