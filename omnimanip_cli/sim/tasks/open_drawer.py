"""open_drawer: "open the drawer".

Scene: a fixed cabinet (``cabinet``, see ``_cabinet.py``) facing the robot, its top drawer closed on
the slide joint ``cabinet/drawer_slide``, a horizontal bar handle (site ``cabinet/drawer/handle``);
one to three distractors.
Success: the drawer is out by at least 60 percent of its travel.
Oracle: top-down grasp straddling the bar (one finger between bar and drawer front, so the pull is
held by the finger, not by friction), pull 95 percent of the travel along the drawer axis, let go,
lift away.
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

OPEN_FRACTION = 0.60  # TASKS.md
PULL_FRACTION = 0.95
GRIP_OPENING = 0.5  # 2 cm per finger: the far finger still fits between bar and front
PULL_SPEED = 0.08


@register_task
class OpenDrawer(Task):
    id = "open_drawer"
    instruction = "open the drawer"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "cabinet"), ("pull", None, "cabinet"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng, y_range=cab.DISTRACTOR_Y)
        cabinet, cabinet_params = cab.build_cabinet(rng, layout, sample_scale(rng))
        distractors, distractor_params = add_distractors(layout, rng)
        params: dict[str, Any] = {"cabinet": cabinet_params, "initial_open_fraction": 0.0,
                                  "distractors": distractor_params}
        return TaskScene(objects=[cabinet, *distractors], params=params, initial_joints={cab.SLIDE_JOINT: 0.0},
                         workspace_center=(0.58, 0.0, 0.08))

    def success(self, state: SimState, scene: TaskScene) -> bool:
        return bool(self.diagnostics(state, scene)["open_fraction"] >= OPEN_FRACTION)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        return cab.drawer_diagnostics(state, scene)

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        yaw = cab.cabinet_yaw(gt.object_pose(cab.NAME))
        handle = gt.part_position(cab.NAME, cab.HANDLE_PART)
        grasp = cab.handle_grasp_pose(env, handle, yaw)
        above = grasp.copy()
        above[2, 3] += 0.12
        scripted.move_to(env, above, gripper=GRIP_OPENING)
        scripted.move_to(env, grasp, speed=0.12)
        scripted.set_gripper(env, scripted.CLOSED, 0.6)
        pull = PULL_FRACTION * gt.params["cabinet"]["travel"] * np.array([np.cos(yaw), np.sin(yaw), 0.0])
        scripted.move_by(env, pull, speed=PULL_SPEED)
        scripted.set_gripper(env, GRIP_OPENING, 0.4)
        scripted.lift(env, 0.10)
