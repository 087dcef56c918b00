"""close_drawer: "close the drawer".

Scene: the cabinet of ``open_drawer`` (``cabinet``, see ``_cabinet.py``) with its drawer starting out
by 70 to 100 percent of its travel on ``cabinet/drawer_slide``; one to three distractors.
Success: the drawer is within 1 cm of closed.
Oracle: no grasp. Closed fingers come down just in front of the bar handle (site
``cabinet/drawer/handle``) and push it along the drawer axis 4 mm past the closed position (the
slide's limit stops the drawer), then back off and lift.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.tasks import _cabinet as cab
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

CLOSED_WITHIN = 0.01  # m, TASKS.md
START_OPEN = (0.70, 1.00)  # fraction of the travel, TASKS.md
FINGER_HALF_WIDTH = 0.01  # closed fingers, along the TCP x axis
OVERTRAVEL = 0.004
PUSH_SPEED = 0.10


@register_task
class CloseDrawer(Task):
    id = "close_drawer"
    instruction = "close the drawer"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (("push", None, "cabinet"),)

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng, y_range=cab.DISTRACTOR_Y)
        cabinet, cabinet_params = cab.build_cabinet(rng, layout, sample_scale(rng))
        start = float(rng.uniform(*START_OPEN))
        distractors, distractor_params = add_distractors(layout, rng)
        params: dict[str, Any] = {"cabinet": cabinet_params, "initial_open_fraction": start,
                                  "distractors": distractor_params}
        return TaskScene(objects=[cabinet, *distractors], params=params,
                         initial_joints={cab.SLIDE_JOINT: start * cabinet_params["travel"]},
                         workspace_center=(0.58, 0.0, 0.08))

    def success(self, state: SimState, scene: TaskScene) -> bool:
        return bool(self.diagnostics(state, scene)["drawer_opening"] <= CLOSED_WITHIN)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        return cab.drawer_diagnostics(state, scene)

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        yaw = cab.cabinet_yaw(gt.object_pose(cab.NAME))
        front = np.array([np.cos(yaw), np.sin(yaw), 0.0])  # out of the drawer, towards the robot
        handle = gt.part_position(cab.NAME, cab.HANDLE_PART)
        closed_handle = handle - gt.joint_value(cab.SLIDE_JOINT) * front
        touch = cab.HANDLE_RADIUS + FINGER_HALF_WIDTH
        # fingers close along the bar, so their flat faces meet it
        tcp_yaw = scripted.nearest_yaw(env, yaw)
        start = scripted.down_pose(handle + (touch + 0.02) * front, tcp_yaw)
        above = start.copy()
        above[2, 3] += 0.12
        scripted.move_to(env, above, gripper=scripted.CLOSED)
        scripted.move_to(env, start, speed=0.12)
        scripted.move_to(env, scripted.down_pose(closed_handle + (touch - OVERTRAVEL) * front, tcp_yaw),
                         speed=PUSH_SPEED)
        scripted.move_by(env, 0.04 * front)
        scripted.lift(env, 0.10)
