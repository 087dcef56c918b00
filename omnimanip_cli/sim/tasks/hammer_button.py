"""hammer_button: "hammer the button".

Scene: a hammer lying flat (``hammer``: a handle box along x and a head block across its +x end,
bottoms flush; sites ``hammer/head`` (head centre), ``hammer/face`` (centre of the head's bottom
face, which strikes), ``hammer/handle`` (grasp point on the handle, 3.5 cm from the head),
``hammer/handle_end``), the suite's push button fixed on the table (``button``, from ``_button.py``:
cap on the spring-loaded slide joint ``button/cap/press``, value = depression, 10 mm travel; site
``button/cap/top``), one to three distractors.
Success, judged at episode end from the state (the core has no per-step hook and the button's latch
cannot tell what pressed it, so "while the hammer is held" means held at the end): the cap is down
at least the button's threshold (60 % of its travel, 6 mm, ``params["button"]["threshold"]``), the
hammer's head touches the cap, both fingers hold the hammer, and no robot geom touches the button
(the hammer pressed it, not the hand).
Oracle: top-down grasp on the handle (ramped closing), lift above every object, turn the hammer so
its handle points along y towards the table's centre line (kept free of distractors by the
layout), bring the head's face over the cap, press it 80 % of the travel down and hold.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.geometry.transforms import pose, rot_z
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.sim import motions, scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, quat_z
from omnimanip_cli.sim.tasks._button import build_button, press_depth
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

PRESS_JOINT = "button/cap/press"  # depression in metres, 0 = up (see _button.py)
PRESS_DEPTH_FRACTION = 0.8  # how far the oracle pushes the cap: past the 60 % threshold, short of the stop
GRASP_FROM_HEAD = 0.035


def hammer(name: str, scale: float, handle_rgba: tuple[float, ...], head_rgba: tuple[float, ...]) -> tuple[Body, dict]:
    """A hammer lying flat, head on +x; origin at the bottom centre of its length."""
    handle_len, handle_w, handle_h = 0.17 * scale, 0.022, 0.016
    # the head is longer than the cap is wide, so only the head can reach the cap
    head_len, head_w, head_h = 0.06 * scale, 0.09 * scale, 0.030
    total = handle_len + head_len
    x_back = -total / 2.0
    x_head = x_back + handle_len  # the head's back face
    body = Body(name, free=True)
    body.box("handle", (handle_len / 2.0, handle_w / 2.0, handle_h / 2.0),
             (x_back + handle_len / 2.0, 0, handle_h / 2.0), rgba=handle_rgba, density=700.0)
    head_x = x_head + head_len / 2.0
    body.box("head", (head_len / 2.0, head_w / 2.0, head_h / 2.0), (head_x, 0, head_h / 2.0),
             rgba=head_rgba, density=1500.0)
    body.site("head", (head_x, 0, head_h / 2.0))
    body.site("face", (head_x, 0, 0))
    body.site("handle", (x_head - GRASP_FROM_HEAD, 0, handle_h / 2.0))
    body.site("handle_end", (x_back, 0, handle_h / 2.0))
    dims = {"length": total, "handle_length": handle_len, "handle_width": handle_w, "handle_height": handle_h,
            "head_length": head_len, "head_width": head_w, "head_height": head_h}
    return body, dims


def handle_side(button_y: float) -> float:
    """+1 or -1: the world y direction in which the handle points while the head is on the button
    (towards the table's centre line, where the TCP stays reachable)."""
    return -1.0 if button_y >= 0.0 else 1.0


@register_task
class HammerButton(Task):
    id = "hammer_button"
    instruction = "hammer the button"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "hammer"), ("hammer", "hammer", "button"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        hammer_scale, button_scale = sample_scale(rng), sample_scale(rng)
        cap_color = str(rng.choice(["red", "green", "yellow", "blue"]))
        button_body, button_dims = build_button("button", button_scale, COLORS[cap_color])
        b_spot = layout.place(button_dims["base_radius"] + 0.01)
        button_body.pos, button_body.quat = (b_spot.x, b_spot.y, 0.0), quat_z(b_spot.yaw)
        # keep clear where the handle will lie while the head presses: towards the table's centre line
        layout.reserve(b_spot.xy + [0.0, 0.11 * handle_side(b_spot.y)], 0.06)
        hammer_body, hammer_dims = hammer("hammer", hammer_scale, COLORS["brown"], COLORS["grey"])
        h_spot = layout.place(hammer_dims["length"] / 2.0)
        hammer_body.pos, hammer_body.quat = (h_spot.x, h_spot.y, 0.0), quat_z(h_spot.yaw)
        distractors, distractor_params = add_distractors(layout, rng)
        d = hammer_dims
        objects = [
            SceneObject("hammer", "task", "hammer", hammer_body, (d["length"], d["head_width"], d["head_height"]),
                        "none"),
            SceneObject("button", "task", "button", button_body,
                        (2 * button_dims["base_radius"],) * 2 + (button_dims["height"],), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "hammer": {"x": h_spot.x, "y": h_spot.y, "yaw": h_spot.yaw, "scale": hammer_scale, **hammer_dims},
            "button": {"x": b_spot.x, "y": b_spot.y, "yaw": b_spot.yaw, "scale": button_scale, "color": cap_color,
                       **button_dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        head = state.geoms_named("hammer/head")
        return {
            "press_depth": press_depth(state, "button"),
            "threshold": scene.params["button"]["threshold"],
            "head_on_cap": state.touching(head, state.object_geoms("button/cap")),
            "hammer_held": state.is_grasped("hammer"),
            "robot_touches_button": state.robot_touching("button"),
        }

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["press_depth"] >= d["threshold"] and d["head_on_cap"] and d["hammer_held"]
                    and not d["robot_touches_button"])

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        motions.grasp_lying(env, gt, "hammer", "handle", "head")  # TCP x along the hammer, towards the head
        grasp_z = env.target_pose[2, 3]
        tallest = max(o.extents[2] for o in gt.scene.objects if o.name != "hammer")
        scripted.move_by(env, (0.0, 0.0, tallest + 0.08 - grasp_z), speed=0.15)

        # the face in the TCP frame (rigid grasp), read from the actual poses
        T_tcp = env.state.tcp_pose()
        face_in_tcp = T_tcp[:3, :3].T @ (gt.part_position("hammer", "face") - T_tcp[:3, 3])
        cap = gt.part_position("button", "cap/top")
        T_h = gt.object_pose("hammer")
        # the handle lies where build() kept clear: head yaw points away from the table's centre line
        head_yaw = np.arctan2(-handle_side(float(cap[1])), 0.0)
        turn = float(head_yaw - np.arctan2(T_h[1, 0], T_h[0, 0]))
        turn = (turn + np.pi) % (2 * np.pi) - np.pi
        R_now = env.target_pose[:3, :3]
        press = PRESS_DEPTH_FRACTION * gt.params["button"]["travel"]

        def tcp_for(face_goal: np.ndarray, R: np.ndarray) -> np.ndarray:
            return pose(R, face_goal - R @ face_in_tcp)

        above = cap.copy()
        above[2] = float(gt.part_position("hammer", "face")[2])  # carried at the lift height
        for t in (turn, turn - np.sign(turn) * 2 * np.pi):
            R = rot_z(t) @ R_now
            plan = [tcp_for(above, R), tcp_for(cap + [0.0, 0.0, 0.03], R), tcp_for(cap - [0.0, 0.0, press], R)]
            if scripted.path_reachable(env, plan):
                break
        else:
            raise IKError(f"hammer: no wrist turn brings the head over the button at {np.round(cap, 3).tolist()}")
        scripted.move_to(env, plan[0], speed=0.2, turn_speed=1.0)
        scripted.move_to(env, plan[1], speed=0.1)
        scripted.move_to(env, plan[2], speed=0.03, settle=0.3)
