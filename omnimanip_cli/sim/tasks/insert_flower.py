"""insert_flower: "insert the flower into the vase".

Scene: a flower lying on the table (``flower``: a green stem and a round head on its +x end; the
head props that end up, so the stem rests tilted by ~4 degrees inside the level canonical frame;
sites ``flower/stem_end`` (the stem's lower end, on the axis), ``flower/stem_top`` (where the stem
meets the head), ``flower/head`` (head centre), ``flower/grasp`` (on the stem, clear of the head)),
an upright vase (``vase``: open cylinder, sites ``vase/rim``, ``vase/bottom``), one to three distractors.
Success: the stem's lower end (``stem_end``, not merely whichever end is lower) lies inside the vase
(within its inner radius, between floor and rim, in the vase frame), the stem axis stem_end ->
stem_top is within 30 degrees of world +z (so the head is up), and no robot geom touches the flower.
Oracle: top-down grasp just below the head, lift, carry over the vase, turn 90 degrees about the
finger axis so the stem hangs below the hand, lower the stem end to 1.2 cm above the vase floor,
release (see ``_insertion.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.geometry.transforms import quat_from_matrix, rot_y
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, add_open_cylinder, point_in_open_cylinder, quat_z
from omnimanip_cli.sim.tasks import _insertion
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

MAX_TILT_DEG = 30.0


def flower(name: str, scale: float, head_rgba: tuple[float, ...]) -> tuple[Body, dict]:
    """A flower lying on the table, head on +x. Origin under the stem's lower end, frame level."""
    r_stem, length, r_head = 0.004, 0.21 * scale, 0.019 * scale
    head_offset = 0.6 * r_head  # head centre beyond the stem's top end, overlapping it
    reach = length + head_offset
    # resting on the stem's end and on the head: the axis rises by this angle towards the head
    pitch = float(np.arcsin((r_head - r_stem) / reach))
    axis = np.array([np.cos(pitch), 0.0, np.sin(pitch)])
    start = np.array([0.0, 0.0, r_stem])  # the stem's lower end, on the axis

    def along(s: float) -> np.ndarray:
        return start + s * axis

    q_axis = quat_from_matrix(rot_y(np.pi / 2.0 - pitch))  # cylinder z onto the tilted axis
    body = Body(name, free=True)
    body.cylinder("stem", r_stem, length / 2.0, along(length / 2.0), q_axis, rgba=COLORS["green"], density=600.0)
    body.cylinder("sepal", r_stem * 2.0, 0.004, along(length - 0.004), q_axis, rgba=COLORS["green"], density=600.0)
    body.sphere("head", r_head, along(reach), rgba=head_rgba, density=300.0)
    body.site("stem_end", along(0.0))
    body.site("stem_top", along(length))
    body.site("head", along(reach))
    # the pads (20 mm wide) stay 8 mm clear of the head sphere
    body.site("grasp", along(reach - r_head - 0.018))
    return body, {"stem_radius": r_stem, "stem_length": length, "head_radius": r_head, "pitch": pitch}


def vase(name: str, scale: float, rgba: tuple[float, ...]) -> tuple[Body, dict]:
    """An upright open cylinder with a heavy base; a released flower leans at most ~21 degrees."""
    outer, height, wall, base = 0.032 * scale, 0.12 * scale, 0.005, 0.010
    body = Body(name, free=True)
    add_open_cylinder(body, "", outer, height, wall, base, rgba, n_walls=16, density=1500.0)
    return body, {"outer_radius": outer, "inner_radius": outer - wall, "height": height, "base": base}


@register_task
class InsertFlower(Task):
    id = "insert_flower"
    instruction = "insert the flower into the vase"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "flower"), ("insert", "flower", "vase"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        flower_scale, vase_scale = sample_scale(rng), sample_scale(rng)
        vase_color = str(rng.choice(["blue", "white", "teal", "grey"]))
        head_color = str(rng.choice(["red", "yellow", "pink", "orange", "purple"]))
        vase_body, vase_dims = vase("vase", vase_scale, COLORS[vase_color])
        v_spot = layout.place(vase_dims["outer_radius"] + 0.03)
        vase_body.pos, vase_body.quat = (v_spot.x, v_spot.y, 0.0), quat_z(v_spot.yaw)
        flower_body, flower_dims = flower("flower", flower_scale, COLORS[head_color])
        half = (flower_dims["stem_length"] + 2.0 * flower_dims["head_radius"]) / 2.0
        f_spot = layout.place(half)
        yaw = f_spot.yaw
        # the layout spot is the flower's middle; its frame origin is the stem's lower end
        origin = np.array([f_spot.x, f_spot.y]) - half * np.array([np.cos(yaw), np.sin(yaw)])
        flower_body.pos, flower_body.quat = (float(origin[0]), float(origin[1]), 0.0005), quat_z(yaw)
        distractors, distractor_params = add_distractors(layout, rng)
        L, rh = flower_dims["stem_length"], flower_dims["head_radius"]
        vo = vase_dims["outer_radius"]
        objects = [
            SceneObject("flower", "task", "flower", flower_body, (L + 1.6 * rh, 2 * rh, 2 * rh), "none"),
            SceneObject("vase", "task", "vase", vase_body, (2 * vo, 2 * vo, vase_dims["height"]), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "flower": {"x": float(origin[0]), "y": float(origin[1]), "yaw": yaw, "scale": flower_scale,
                       "head_color": head_color, **flower_dims},
            "vase": {"x": v_spot.x, "y": v_spot.y, "yaw": v_spot.yaw, "scale": vase_scale, "color": vase_color,
                     **vase_dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, episode_seconds=1.0)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        v = scene.params["vase"]
        end, top = state.part_position("flower", "stem_end"), state.part_position("flower", "stem_top")
        where = point_in_open_cylinder(state.object_pose("vase"), end, v["inner_radius"], v["base"],
                                        v["height"])
        return {
            "end_inside": where["inside"], "end_radial": where["radial"], "end_height_in_vase": where["height"],
            "tilt_deg": float(np.degrees(_insertion.axis_tilt(end, top))),
            "released": state.is_released("flower"),
        }

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["end_inside"] and d["tilt_deg"] <= MAX_TILT_DEG and d["released"])

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        _insertion.insert_hanging(env, gt, "flower", "grasp", "stem_end", "stem_top", "vase")
