"""recycle_battery: "recycle the battery".

Scene: a battery (``battery``: a 9-volt style block lying flat, terminals on its +x end; sites
``battery/center``, ``battery/terminals``, ``battery/top``), a recycling bin (``bin``: an open box,
sites ``bin/opening``, ``bin/bottom``; +x is the side with the recycling mark) and 1-3 distractors.
Success: the battery's centre is inside the bin's inner volume (below the rim) and no part of the
robot touches the battery.
Oracle: top-down grasp across the battery's width, carry above the bin at a safe height, lower,
release, retreat.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, add_open_box, quat_axis_to, quat_z
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

CARRY_HEIGHT = 0.26  # TCP height while carrying: clears the tallest distractor (about 0.19 m)
PALM_CLEARANCE = 0.10


def battery(name: str, scale: float) -> tuple[Body, dict[str, float]]:
    """A 9 V battery lying flat: body 4.8 x 2.6 x 1.7 cm at scale 1, two terminals on +x."""
    lx, ly, lz = 0.048 * scale, 0.026 * scale, 0.017 * scale
    body = Body(name, free=True)
    body.box("case", (lx / 2, ly / 2, lz / 2), (0, 0, lz / 2), rgba=COLORS["dark"], density=1800.0)
    body.box("label", (lx * 0.3, ly / 2 + 0.0005, lz * 0.35), (-lx * 0.05, 0, lz / 2), rgba=COLORS["orange"],
             collide=False)
    for tag, y in (("plus", ly * 0.22), ("minus", -ly * 0.22)):
        body.cylinder(f"terminal_{tag}", 0.0035 * scale, 0.0025, (lx / 2 + 0.0025, y, lz / 2), quat_axis_to("x"),
                      rgba=COLORS["grey"], density=3000.0)
    body.site("center", (0, 0, lz / 2))
    body.site("top", (0, 0, lz))
    body.site("terminals", (lx / 2 + 0.005, 0, lz / 2))
    return body, {"length": lx, "width": ly, "height": lz}


def recycling_bin(name: str, scale: float) -> tuple[Body, dict[str, float]]:
    """An open green bin, inner 15 x 13 cm and 9 cm tall at scale 1, with a mark on its +x wall."""
    # a thick floor: a dropped battery hits it at ~1.3 m/s and soft contacts let it sink a few mm
    inner_x, inner_y, height, wall, base = 0.15 * scale, 0.13 * scale, 0.09 * scale, 0.008, 0.016
    body = Body(name, free=True)
    add_open_box(body, "", (inner_x, inner_y), height, wall, base, COLORS["green"], density=400.0)
    body.box("mark", (0.0006, inner_y * 0.2, height * 0.2), (inner_x / 2 + wall + 0.0006, 0, height * 0.55),
             rgba=COLORS["white"], collide=False)
    return body, {"inner_x": inner_x, "inner_y": inner_y, "height": height, "wall": wall, "base": base}


@register_task
class RecycleBattery(Task):
    id = "recycle_battery"
    instruction = "recycle the battery"
    expected_stages = (("grasp", None, "battery"), ("place", "battery", "bin"))

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        bin_scale, battery_scale = sample_scale(rng), sample_scale(rng)
        bin_body, bin_dims = recycling_bin("bin", bin_scale)
        bin_radius = float(np.hypot(bin_dims["inner_x"], bin_dims["inner_y"])) / 2 + bin_dims["wall"]
        bin_spot = layout.place(bin_radius)
        bin_body.pos, bin_body.quat = (bin_spot.x, bin_spot.y, 0.0), quat_z(bin_spot.yaw)

        battery_body, battery_dims = battery("battery", battery_scale)
        # keep-out of the hand's palm (0.1 m either side of the TCP along the fingers) while grasping
        battery_spot = layout.place(PALM_CLEARANCE)
        battery_body.pos, battery_body.quat = (battery_spot.x, battery_spot.y, 0.0), quat_z(battery_spot.yaw)

        distractors, distractor_params = add_distractors(layout, rng, avoid_colors=("green",))
        objects = [
            SceneObject("battery", "task", "battery", battery_body,
                        (battery_dims["length"] + 0.005, battery_dims["width"], battery_dims["height"]), "none"),
            SceneObject("bin", "task", "recycling_bin", bin_body,
                        (bin_dims["inner_x"] + 2 * bin_dims["wall"], bin_dims["inner_y"] + 2 * bin_dims["wall"],
                         bin_dims["height"]), "z2"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "bin": {"x": bin_spot.x, "y": bin_spot.y, "yaw": bin_spot.yaw, "scale": bin_scale, **bin_dims},
            "battery": {"x": battery_spot.x, "y": battery_spot.y, "yaw": battery_spot.yaw, "scale": battery_scale,
                        **battery_dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, episode_seconds=0.8)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        dims = scene.params["bin"]
        T_bin = state.object_pose("bin")
        centre = state.part_position("battery", "center")
        local = T_bin[:3, :3].T @ (centre - T_bin[:3, 3])
        inside = bool(
            abs(local[0]) <= dims["inner_x"] / 2
            and abs(local[1]) <= dims["inner_y"] / 2
            and dims["base"] - 0.002 <= local[2] <= dims["height"]
        )
        return {"inside_bin": inside, "battery_in_bin_frame": local.tolist(), "released": state.is_released("battery")}

    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(d["inside_bin"] and d["released"])

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        T_battery = gt.object_pose("battery")
        centre = gt.part_position("battery", "center")
        yaw = float(np.arctan2(T_battery[1, 0], T_battery[0, 0]))
        # pads reach 11 mm below the TCP: keep them off the table
        grasp_at = np.array([centre[0], centre[1], max(centre[2], 0.013)])
        scripted.grasp_top_down(env, grasp_at, yaw=yaw, symmetric=True, approach_height=0.10)
        scripted.lift(env, CARRY_HEIGHT - grasp_at[2], speed=0.2)
        opening = gt.part_position("bin", "opening")
        # across at carry height, then down until the battery hangs just below the rim; let go there
        release_at = np.array([opening[0], opening[1], opening[2] + 0.005])
        scripted.place_top_down(env, release_at, approach_height=CARRY_HEIGHT - release_at[2], release=False)
        scripted.set_gripper(env, 0.6, 0.4)
        scripted.move_by(env, (0.0, 0.0, 0.08))
