"""omnimanip: OmniManip (CVPR 2025) as a command-line toolchain of stage-wise artifacts."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from omnimanip_cli.artifacts.models import ExecutionArtifact
    from omnimanip_cli.environment.protocol import Environment

__version__ = "0.1.0"


def execute(run_dir: Any, env: Environment, **kwargs: Any) -> ExecutionArtifact:
    """Execute a planned run in any Environment (a real robot, another simulator); see omnimanip_cli.api."""
    from omnimanip_cli.api import execute as _execute

    return _execute(run_dir, env, **kwargs)
