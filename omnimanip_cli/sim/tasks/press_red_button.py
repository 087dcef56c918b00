"""press_red_button: "press the red button".

Scene: two buttons on their own fixed bases (``_button.build_button``): ``red_button`` and one of
another colour named after it (``blue_button``, ``green_button``, ...), one to three distractors in
colours far from red. Parts: ``<button>/cap/top`` (the point to press), ``<button>/base_top``;
joints ``<button>/cap/press`` (cap depression, m) and ``<button>/latch/slide`` (press memory).
Success (judged at the episode end, over the whole episode through the latches): the red button was
pressed past 60 % of its travel, and the other button never was (neither latched nor down now).
Oracle: close the gripper, descend with the closed fingertips onto the red cap, press it to 90 % of
its travel, hold, lift away.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, SceneObject, quat_z
from omnimanip_cli.sim.tasks._button import (
    build_button,
    latched_depth,
    press_depth,
    pressed_during_episode,
)
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

TARGET = "red_button"
OTHER_COLORS = ("blue", "green", "yellow", "purple")
# distractors must not look like the target (nothing reddish on the table but the red button)
REDDISH = ("red", "orange", "pink")
PRESS_FRACTION = 0.9


def _other_name(scene_params: dict[str, Any]) -> str:
    return f"{scene_params['other_button']['color']}_button"


@register_task
class PressRedButton(Task):
    id = "press_red_button"
    instruction = "press the red button"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (("press", None, "red_button"),)

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        other_color = str(rng.choice(OTHER_COLORS))
        objects, params = [], {}
        for name, color, key in ((TARGET, "red", "red_button"), (f"{other_color}_button", other_color, "other_button")):
            scale = sample_scale(rng)
            body, dims = build_button(name, scale, COLORS[color])
            spot = layout.place(dims["base_radius"] + 0.01)
            body.pos, body.quat = (spot.x, spot.y, 0.0), quat_z(spot.yaw)
            d = 2 * dims["base_radius"]
            objects.append(SceneObject(name, "task", "button", body, (d, d, dims["height"]), "z"))
            params[key] = {"name": name, "color": color, "x": spot.x, "y": spot.y, "yaw": spot.yaw,
                           "scale": scale, **dims}
        distractors, distractor_params = add_distractors(layout, rng, avoid_colors=REDDISH)
        params["distractors"] = distractor_params
        return TaskScene(objects=[*objects, *distractors], params=params)

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["red_pressed"] and not d["other_pressed"])

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        red, other = scene.params["red_button"], scene.params["other_button"]
        other_name = _other_name(scene.params)
        return {
            "red_pressed": pressed_during_episode(state, TARGET, red["travel"]),
            "other_pressed": pressed_during_episode(state, other_name, other["travel"]),
            "red_depth_now": press_depth(state, TARGET),
            "red_latched": latched_depth(state, TARGET),
            "other_depth_now": press_depth(state, other_name),
            "other_latched": latched_depth(state, other_name),
            "threshold": red["threshold"],
        }

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        top = gt.part_position(TARGET, "cap/top")
        travel = gt.params["red_button"]["travel"]
        yaw = scripted.nearest_yaw(env, 0.0, np.pi / 2)
        touch = top + [0.0, 0.0, scripted.PAD_HALF_HEIGHT]  # fingertips on the cap
        scripted.set_gripper(env, scripted.CLOSED, 0.4)
        scripted.move_to(env, scripted.down_pose(touch + [0.0, 0.0, 0.10], yaw))
        scripted.move_to(env, scripted.down_pose(touch + [0.0, 0.0, 0.01], yaw), speed=0.1)
        scripted.move_to(env, scripted.down_pose(touch - [0.0, 0.0, PRESS_FRACTION * travel], yaw), speed=0.03)
        scripted.wait(env, 0.3)
        scripted.move_by(env, (0.0, 0.0, 0.10), speed=0.15)
