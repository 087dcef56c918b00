"""insert_pen: "insert the pen into the holder".

Scene: a pen lying on the table (``pen``: a cylinder body, a cap on its back end and a narrow tip on
+x; sites ``pen/tip``, ``pen/back`` (the two axis ends), ``pen/grasp_tip`` and ``pen/grasp_back``
(2.5 cm in from either end, where a top-down grasp holds it), ``pen/centre``), an upright pen holder
(``holder``: open cylinder, sites ``holder/rim``, ``holder/bottom``), one to three distractors.
Success: the pen's lower axis end lies inside the holder (within its inner radius, between floor
and rim, in the holder frame), the pen axis is within 25 degrees of vertical, and no robot geom
touches the pen.
Oracle: top-down grasp near one end, lift, turn 90 degrees about the finger axis so the pen hangs,
carry over the holder, lower the end to 1.2 cm above the floor, release (see ``_insertion.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import (
    COLORS,
    Body,
    SceneObject,
    add_open_cylinder,
    point_in_open_cylinder,
    quat_axis_to,
    quat_z,
)
from omnimanip_cli.sim.tasks import _insertion
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

MAX_TILT_DEG = 25.0
GRASP_INSET = 0.025  # grasp sites this far in from each end


def pen(name: str, scale: float, rgba: tuple[float, ...], cap_rgba: tuple[float, ...]) -> tuple[Body, dict]:
    """A pen lying along +x (tip on +x), axis at height = radius; origin under the axis midpoint."""
    r, length = 0.007 * scale, 0.145 * scale
    tip_len, cap_len = 0.012 * scale, 0.035 * scale
    body_len = length - tip_len
    body = Body(name, free=True)
    # rolling friction (condim 6): on MuJoCo 3.2 a pen lying on the table rolled off at 4 cm/s
    rolling = {"condim": 6}
    x0 = -length / 2.0  # back end
    barrel = body_len - cap_len
    body.cylinder("barrel", r, barrel / 2.0, (x0 + cap_len + barrel / 2.0, 0, r), quat_axis_to("x"),
                  rgba=rgba, density=900.0, **rolling)
    body.cylinder("cap", r, cap_len / 2.0, (x0 + cap_len / 2.0, 0, r), quat_axis_to("x"), rgba=cap_rgba, density=900.0,
                  **rolling)
    body.cylinder("tip", 0.55 * r, tip_len / 2.0, (length / 2.0 - tip_len / 2.0, 0, r), quat_axis_to("x"),
                  rgba=COLORS["grey"], density=900.0, **rolling)
    body.site("tip", (length / 2.0, 0, r))
    body.site("back", (x0, 0, r))
    body.site("grasp_tip", (length / 2.0 - GRASP_INSET - tip_len * 0.5, 0, r))
    body.site("grasp_back", (x0 + GRASP_INSET, 0, r))
    body.site("centre", (0, 0, r))
    return body, {"radius": r, "length": length}


def holder(name: str, scale: float, rgba: tuple[float, ...]) -> tuple[Body, dict]:
    """An upright open cylinder, narrow enough that a released pen leans at most ~17 degrees."""
    outer, height, wall, base = 0.019 * scale, 0.085 * scale, 0.004, 0.006
    body = Body(name, free=True)
    add_open_cylinder(body, "", outer, height, wall, base, rgba, n_walls=14, density=1200.0)
    return body, {"outer_radius": outer, "inner_radius": outer - wall, "height": height, "base": base}


@register_task
class InsertPen(Task):
    id = "insert_pen"
    instruction = "insert the pen into the holder"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "pen"), ("insert", "pen", "holder"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        pen_scale, holder_scale = sample_scale(rng), sample_scale(rng)
        holder_color = str(rng.choice(["blue", "dark", "teal", "brown"]))
        pen_color = str(rng.choice(["red", "yellow", "green", "orange"]))
        holder_body, holder_dims = holder("holder", holder_scale, COLORS[holder_color])
        h_spot = layout.place(holder_dims["outer_radius"] + 0.03)
        holder_body.pos, holder_body.quat = (h_spot.x, h_spot.y, 0.0), quat_z(h_spot.yaw)
        pen_body, pen_dims = pen("pen", pen_scale, COLORS[pen_color], COLORS["white"])
        p_spot = layout.place(pen_dims["length"] / 2.0)
        pen_body.pos, pen_body.quat = (p_spot.x, p_spot.y, 0.0), quat_z(p_spot.yaw)
        distractors, distractor_params = add_distractors(layout, rng)
        r, L = pen_dims["radius"], pen_dims["length"]
        ho = holder_dims["outer_radius"]
        objects = [
            SceneObject("pen", "task", "pen", pen_body, (L, 2 * r, 2 * r), "none"),
            SceneObject("holder", "task", "pen_holder", holder_body, (2 * ho, 2 * ho, holder_dims["height"]), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "pen": {"x": p_spot.x, "y": p_spot.y, "yaw": p_spot.yaw, "scale": pen_scale, "color": pen_color,
                    **pen_dims},
            "holder": {"x": h_spot.x, "y": h_spot.y, "yaw": h_spot.yaw, "scale": holder_scale,
                       "color": holder_color, **holder_dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, episode_seconds=1.0)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        h = scene.params["holder"]
        low, high = _insertion.lower_end(state, "pen", "tip", "back")
        where = point_in_open_cylinder(
            state.object_pose("holder"), low, h["inner_radius"], h["base"], h["height"])
        return {
            "end_inside": where["inside"], "end_radial": where["radial"], "end_height_in_holder": where["height"],
            "tilt_deg": float(np.degrees(_insertion.axis_tilt(low, high))),
            "released": state.is_released("pen"),
        }

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["end_inside"] and d["tilt_deg"] <= MAX_TILT_DEG and d["released"])

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        floor = gt.part_position("holder", "bottom")
        # either end may go down (the predicate takes the lower one): hang the end nearer the holder
        near_tip = np.linalg.norm(gt.part_position("pen", "tip")[:2] - floor[:2]) <= np.linalg.norm(
            gt.part_position("pen", "back")[:2] - floor[:2])
        hanging, other, grasp = ("tip", "back", "grasp_back") if near_tip else ("back", "tip", "grasp_tip")
        _insertion.insert_hanging(env, gt, "pen", grasp, hanging, other, "holder")
