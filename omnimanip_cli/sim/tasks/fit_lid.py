"""fit_lid: "fit the lid onto the teapot".

Scene: a teapot without its lid (``teapot``, see ``_teapot.py``: +x towards the handle, spout on
-x; sites ``teapot/rim`` (opening centre, z = opening axis), ``teapot/handle``, ``teapot/spout``,
``teapot/bottom``), its loose lid standing on the table (``lid``: a plug that drops into the
opening with 3 mm play, a disc resting on the rim, a knob; sites ``lid/knob``, ``lid/seat``) and
1-3 distractors.
Success: the lid rests on the teapot (touching it, its seat within 1 cm of the rim plane along the
opening axis, slower than 5 cm/s), its seat centre within 1.5 cm of the opening axis, its axis
tilted under 15 degrees from the opening axis, and no part of the robot touching it.
Oracle: top-down grasp of the knob, lift, carry the seat above the rim (corrected from the lid's
pose as held), lower to 4 mm above the rim, release, retreat.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.geometry.transforms import tilt_from_vertical
from omnimanip_cli.sim import motions, scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, SceneObject, quat_z
from omnimanip_cli.sim.tasks._teapot import loose_lid, teapot, teapot_dims, teapot_extents, teapot_footprint
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

MAX_OFF_AXIS = 0.015  # TASKS.md: centre within 1.5 cm of the opening axis
MAX_TILT = np.radians(15.0)  # TASKS.md: tilt under 15 degrees
MAX_SEAT_GAP = 0.01  # resting: the seat is within 1 cm of the rim plane ...
MAX_REST_SPEED = 0.05  # ... and the lid has come to rest
CARRY_HEIGHT = 0.28  # TCP height while carrying: clears the tallest distractor
RELEASE_ABOVE_RIM = 0.004


@register_task
class FitLid(Task):
    id = "fit_lid"
    instruction = "fit the lid onto the teapot"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "lid"), ("fit", "lid", "teapot"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        scale = sample_scale(rng)
        dims = teapot_dims(scale)
        color = str(rng.choice(["red", "teal", "purple", "orange", "white"]))
        pot_body = teapot("teapot", dims, COLORS[color], with_lid=False)
        pot_spot = layout.place(teapot_footprint(dims))
        pot_body.pos, pot_body.quat = (pot_spot.x, pot_spot.y, 0.0), quat_z(pot_spot.yaw)

        lid_body, lid = loose_lid("lid", dims, COLORS[color])
        lid_spot = layout.place(lid["disc_radius"] + 0.01)
        lid_body.pos, lid_body.quat = (lid_spot.x, lid_spot.y, 0.0), quat_z(lid_spot.yaw)

        distractors, distractor_params = add_distractors(layout, rng, avoid_colors=(color,))
        d_lid = 2 * lid["disc_radius"]
        objects = [
            SceneObject("teapot", "task", "teapot", pot_body, teapot_extents(dims), "none"),
            SceneObject("lid", "task", "lid", lid_body, (d_lid, d_lid, lid["height"]), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "teapot": {"x": pot_spot.x, "y": pot_spot.y, "yaw": pot_spot.yaw, "color": color, **dims.to_params()},
            "lid": {"x": lid_spot.x, "y": lid_spot.y, "yaw": lid_spot.yaw, **lid},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, episode_seconds=1.0)

    # -- success ------------------------------------------------------------------------------
    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(
            d["touching_teapot"] and abs(d["seat_above_rim"]) <= MAX_SEAT_GAP and d["speed"] <= MAX_REST_SPEED
            and d["off_axis"] <= MAX_OFF_AXIS and d["tilt_deg"] < np.degrees(MAX_TILT) and d["released"]
        )

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        rim = state.part_pose("teapot", "rim")
        axis = rim[:3, 2]
        seat = state.part_position("lid", "seat")
        offset = seat - rim[:3, 3]
        along = float(offset @ axis)
        R_lid_in_pot = rim[:3, :3].T @ state.object_pose("lid")[:3, :3]
        return {
            "off_axis": float(np.linalg.norm(offset - along * axis)),
            "seat_above_rim": along,
            "tilt_deg": float(np.degrees(tilt_from_vertical(R_lid_in_pot))),
            "touching_teapot": state.objects_touching("lid", "teapot"),
            "speed": float(np.linalg.norm(state.body_velocity("lid"))),
            "released": state.is_released("lid"),
        }

    # -- oracle -------------------------------------------------------------------------------
    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        knob = gt.part_position("lid", "knob")
        T = env.target_pose
        yaw = float(np.arctan2(T[1, 0], T[0, 0]))  # the lid is round: keep the wrist as it is
        # pads from 2 mm above the knob top down its side, fingertips clear of the disc
        scripted.grasp_top_down(env, knob - [0.0, 0.0, 0.009], yaw, approach_height=0.10)
        scripted.lift(env, CARRY_HEIGHT - env.target_pose[2, 3])

        rim = gt.part_position("teapot", "rim")
        seat_goal = rim + gt.part_pose("teapot", "rim")[:3, 2] * RELEASE_ABOVE_RIM
        for height, speed in ((0.15, 0.25), (0.03, 0.1), (0.0, 0.04)):
            # move the seat (as held now) to ``height`` above its goal
            motions.move_part_to(env, gt, "lid", "seat", seat_goal + [0.0, 0.0, height], speed=speed)
        scripted.wait(env, 0.2)
        scripted.set_gripper(env, scripted.OPEN, 0.5)
        scripted.move_by(env, (0.0, 0.0, 0.10))
