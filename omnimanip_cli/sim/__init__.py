"""The embedded MuJoCo world: Panda robot, procedural objects, the task suite, cameras.

``MUJOCO_GL`` is set to ``egl`` here, before anything imports mujoco, so rendering works headless.
Heavy names are imported lazily so that ``omnimanip_cli.sim.objects`` stays cheap for task authors.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

__all__ = ["SimEnvironment", "environment_from_scene", "capture"]


def __getattr__(name: str) -> object:
    if name == "SimEnvironment":
        from omnimanip_cli.sim.environment import SimEnvironment

        return SimEnvironment
    if name == "environment_from_scene":
        from omnimanip_cli.sim.scene_file import environment_from_scene

        return environment_from_scene
    if name == "capture":
        from omnimanip_cli.sim.capture import capture

        return capture
    raise AttributeError(name)
