"""pick_cup_on_dish: "pick up the cup on the dish".

Scene: a dish (``dish``, site ``dish/top``) and a cup standing on it (``cup``, sites ``cup/rim``,
``cup/bottom``, ``cup/handle``; handle on the cup's +x), one to three distractors.
Success: the cup is held between both fingers and its bottom is at least 10 cm above the dish top.
Oracle: top-down grasp around the cup body, fingers closing across the handle axis, lift 17 cm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, SceneObject, cup, dish, quat_z
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

LIFT_ABOVE_DISH = 0.10


@register_task
class PickCupOnDish(Task):
    id = "pick_cup_on_dish"
    instruction = "pick up the cup on the dish"
    expected_stages = (("grasp", None, "cup"), ("lift", "cup", "dish"))

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        dish_scale, cup_scale = sample_scale(rng), sample_scale(rng)
        dish_body, dish_dims = dish("dish", dish_scale, COLORS["blue"])
        # the palm reaches 0.1 m either side of the TCP along the fingers: keep tall distractors out
        spot = layout.place(max(dish_dims["radius"] + 0.01, 0.11))
        dish_body.pos, dish_body.quat = (spot.x, spot.y, 0.0), quat_z(spot.yaw)

        cup_body, cup_dims = cup("cup", cup_scale, COLORS[str(rng.choice(["white", "red", "yellow", "green"]))])
        # the cup stands near the dish centre, anywhere its base stays on the plate
        room = dish_dims["radius"] - cup_dims["outer_radius"] - 0.012
        offset = rng.uniform(-1.0, 1.0, 2) * max(room, 0.0) * 0.5
        cup_yaw = float(rng.uniform(-np.pi, np.pi))
        cup_xy = (spot.x + offset[0], spot.y + offset[1])
        cup_body.pos, cup_body.quat = (*cup_xy, dish_dims["thickness"] + 0.0005), quat_z(cup_yaw)

        distractors, distractor_params = add_distractors(layout, rng)
        r, h = cup_dims["outer_radius"], cup_dims["height"]
        objects = [
            SceneObject("cup", "task", "cup", cup_body, (2 * r + 0.03 * cup_scale, 2 * r, h), "none"),
            SceneObject("dish", "task", "dish", dish_body,
                        (2 * dish_dims["radius"],) * 2 + (dish_dims["thickness"] + dish_dims["lip_height"],), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "dish": {"x": spot.x, "y": spot.y, "yaw": spot.yaw, "scale": dish_scale, **dish_dims},
            "cup": {"x": cup_xy[0], "y": cup_xy[1], "yaw": cup_yaw, "scale": cup_scale, **cup_dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params)

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["held"] and d["height_above_dish"] >= LIFT_ABOVE_DISH)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        cup_bottom = state.object_pose("cup")[:3, 3]
        dish_top = state.part_position("dish", "top")
        return {"held": state.is_grasped("cup"), "height_above_dish": float(cup_bottom[2] - dish_top[2])}

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        T_cup = gt.object_pose("cup")
        rim = gt.part_position("cup", "rim")
        cup_yaw = float(np.arctan2(T_cup[1, 0], T_cup[0, 0]))
        # fingers close along the cup's y axis, so the handle (on +x) stays between them, untouched
        grasp_at = np.array([T_cup[0, 3], T_cup[1, 3], rim[2] - 0.025])
        scripted.grasp_top_down(env, grasp_at, yaw=cup_yaw, symmetric=True)
        scripted.lift(env, 0.17)
        scripted.wait(env, 0.3)
