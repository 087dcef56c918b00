"""pour_tea: "pour tea into the cup".

Scene: a teapot (``teapot``, see ``_teapot.py``: +x towards the handle, spout on -x, a fixed lid;
sites ``teapot/handle``, ``teapot/spout``, ``teapot/rim``, ``teapot/bottom``, ``teapot/lid``) holding
10 to 20 tea balls (free bodies ``tea_<i>``, geom ``tea_<i>/ball``, 9 mm radius, 5 g: SIM-NOTES'
pouring settings), a wide teacup without handle (``cup``, sites ``cup/rim``, ``cup/bottom``) and 1-3
distractors. The teapot stands with its handle turned away from the cup: sideways to 35 degrees
back towards the robot (the hand reaches round the handle from outside; facing forward it would
leave the arm's reach), spout towards the cup.
Success: at least half the tea balls have their centre inside the cup's inner volume (below the rim).
Oracle: grasp the handle bar below its upper spoke from outside, fingers closing across it, the
hand tilted ``GRASP_TILT`` from vertical towards the pot; lift; carry the pot upright beside the
cup, turned so that it tilts about world x (the wrist then sweeps from -50 degrees sideways through
vertical to the other side, which IK reaches all over the workspace; tilting about y it does not);
tilt ``POUR_ANGLE`` about the spout's mouth held above the cup, the TCP recomputed every waypoint
from the pot's pose in the hand as it is (it creeps), wait for the tea, tilt back.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.geometry.transforms import pose, rot_x, rot_y, rot_z
from omnimanip_cli.sim import motions, scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, add_open_cylinder, point_in_open_cylinder, quat_z
from omnimanip_cli.sim.tasks._teapot import teapot, teapot_dims, teapot_extents, teapot_footprint
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

TEA_RADIUS = 0.009
TEA_MASS = 0.005
TEA_COUNT = (10, 20)
TEA_CONTACT = {"friction": (0.4, 0.005, 0.0001), "condim": 3, "solref": "0.01 1"}
HANDLE_YAW_JITTER = (np.radians(0.0), np.radians(35.0))  # from sideways towards the robot (reach)
GRASP_TILT = np.radians(50.0)  # hand tilt from vertical at the grasp, towards the pot
POUR_ANGLE = np.radians(125.0)  # SIM-NOTES: ~110 empties an open pot; through the spout 125
MOUTH_ABOVE_RIM = 0.035  # spout mouth above the cup rim while pouring
BOTTOM_START_ABOVE_RIM = 0.015  # the upright pot's bottom above the cup rim when the tilt starts
DESCENT_DEG = (15.0, 60.0)  # the mouth comes down between these tilts: the pot's bottom has left the
# cup's footprint at the first, no tea flows before the second
MOUTH_BACK = 0.012  # the mouth sits this far back from the cup axis: the balls leave it moving forward
POUR_SECONDS = 3.5
HOLD_SECONDS = 2.0


def teacup(name: str, scale: float, rgba: tuple[float, float, float, float]) -> tuple[Body, dict[str, float]]:
    """A wide cup without handle: 10 cm across, 6.5 cm tall at scale 1 (heavy base: balls hit it)."""
    r, h, wall, base = 0.05 * scale, 0.065 * scale, 0.005, 0.008
    body = Body(name, free=True)
    add_open_cylinder(body, "", r, h, wall, base, rgba, n_walls=16, density=1500.0)
    return body, {"outer_radius": r, "inner_radius": r - wall, "height": h, "wall": wall, "base": base}


def tea_balls(teapot_pose: np.ndarray, dims_inner_radius: float, floor_z: float, count: int) -> list[Body]:
    """``count`` balls on a hexagonal grid inside the pot, layer on layer from the floor."""
    spots: list[tuple[float, float, float]] = []
    pitch = 2.0 * TEA_RADIUS + 0.002
    limit = dims_inner_radius - TEA_RADIUS - 0.002
    layer = 0
    while len(spots) < count:
        z = floor_z + TEA_RADIUS + 0.001 + layer * (pitch + 0.001)
        shift = 0.5 * pitch * (layer % 2)
        for row in range(-4, 5):
            for col in range(-4, 5):
                x = (col + 0.5 * (row % 2)) * pitch + shift
                y = row * pitch * np.sqrt(3) / 2.0
                if np.hypot(x, y) <= limit and len(spots) < count:
                    spots.append((x, y, z))
        layer += 1
    balls = []
    for i, local in enumerate(spots):
        world = teapot_pose[:3, :3] @ np.asarray(local) + teapot_pose[:3, 3]
        ball = Body(f"tea_{i}", pos=world, free=True)
        ball.sphere("ball", TEA_RADIUS, rgba=COLORS["brown"], mass=TEA_MASS, **TEA_CONTACT)  # type: ignore[arg-type]
        balls.append(ball)
    return balls


@register_task
class PourTea(Task):
    id = "pour_tea"
    instruction = "pour tea into the cup"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "teapot"), ("pour", "teapot", "cup"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        pot_scale, cup_scale = sample_scale(rng), sample_scale(rng)
        dims = teapot_dims(pot_scale)
        cup_color = str(rng.choice(["white", "blue", "green", "yellow"]))
        cup_body, cup_dims = teacup("cup", cup_scale, COLORS[cup_color])
        # the cup stays near the middle: the pot pours from beside it, 20 cm further out in y
        cup_spot = layout.place(cup_dims["outer_radius"] + 0.01, x_range=(0.42, 0.60), y_range=(-0.10, 0.10))
        cup_body.pos, cup_body.quat = (cup_spot.x, cup_spot.y, 0.0), quat_z(cup_spot.yaw)

        pot_spot = layout.place(teapot_footprint(dims), x_range=(0.40, 0.62), y_range=(-0.20, 0.20))
        side = 1.0 if pot_spot.y >= cup_spot.y else -1.0  # handle away from the cup, spout towards it
        pot_yaw = float(side * (np.pi / 2.0 + rng.uniform(*HANDLE_YAW_JITTER)))
        pot_color = str(rng.choice(["red", "teal", "purple", "orange"]))
        pot_body = teapot("teapot", dims, COLORS[pot_color], with_lid=True)
        pot_body.pos, pot_body.quat = (pot_spot.x, pot_spot.y, 0.0), quat_z(pot_yaw)

        count = int(rng.integers(TEA_COUNT[0], TEA_COUNT[1] + 1))
        T_pot = pose(rot_z(pot_yaw), (pot_spot.x, pot_spot.y, 0.0))
        balls = tea_balls(T_pot, dims.inner_radius, dims.base, count)

        distractors, distractor_params = add_distractors(layout, rng, avoid_colors=(pot_color, cup_color))
        r, h = cup_dims["outer_radius"], cup_dims["height"]
        objects = [
            SceneObject("teapot", "task", "teapot", pot_body, teapot_extents(dims), "none"),
            SceneObject("cup", "task", "cup", cup_body, (2 * r, 2 * r, h), "z"),
            *distractors,
        ]
        params: dict[str, Any] = {
            "teapot": {"x": pot_spot.x, "y": pot_spot.y, "yaw": pot_yaw, "color": pot_color, **dims.to_params()},
            "cup": {"x": cup_spot.x, "y": cup_spot.y, "yaw": cup_spot.yaw, "scale": cup_scale, "color": cup_color,
                    **cup_dims},
            "tea": {"count": count, "radius": TEA_RADIUS, "mass": TEA_MASS, "names": [b.name for b in balls]},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, episode_seconds=1.0,
                         extra_xml={"worldbody": "\n".join(b.to_xml(4) for b in balls)})

    # -- success ------------------------------------------------------------------------------
    def success(self, state: SimState, scene: TaskScene) -> bool:
        d = self.diagnostics(state, scene)
        return bool(2 * d["balls_in_cup"] >= d["balls"])

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        cup = scene.params["cup"]
        T_cup = state.object_pose("cup")
        inside = 0
        for name in scene.params["tea"]["names"]:
            where = point_in_open_cylinder(T_cup, state.body_pose(name)[:3, 3], cup["inner_radius"], cup["base"],
                                           cup["height"], slack=0.0)
            inside += where["inside"]
        return {"balls": len(scene.params["tea"]["names"]), "balls_in_cup": inside,
                "teapot_held": state.is_grasped("teapot")}

    # -- oracle -------------------------------------------------------------------------------
    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        side = self._grasp_handle(env, gt)
        T_pot = gt.object_pose("teapot")
        mouth_local = (np.linalg.inv(T_pot) @ np.append(gt.part_position("teapot", "spout"), 1.0))[:3]
        cup_rim = gt.part_position("cup", "rim")
        pot_path = self._pour_path(mouth_local, side, cup_rim)
        # carry the upright pot above its start pose beside the cup, then lower it there
        T_above = motions.tcp_for_held(env, gt, "teapot", pot_path[0])
        T_above[2, 3] += 0.06
        scripted.move_to(env, T_above, speed=0.15, turn_speed=0.8)
        scripted.move_to(env, motions.tcp_for_held(env, gt, "teapot", pot_path[0]), speed=0.1)
        motions.follow_held(env, gt, "teapot", pot_path[1:])
        # the pot turns a little in the hand under its load: put the mouth back above the cup
        mouth_goal = cup_rim + np.array([0.0, side * MOUTH_BACK, MOUTH_ABOVE_RIM])
        for _ in range(2):
            motions.move_part_to(env, gt, "teapot", "spout", mouth_goal, speed=0.05, settle=0.1)
        scripted.wait(env, HOLD_SECONDS)
        motions.follow_held(env, gt, "teapot", pot_path[::-3])  # tilt back, three times faster

    @staticmethod
    def _grasp_handle(env: SimEnvironment, gt: GroundTruth) -> float:
        """Grasp the handle from outside and lift the pot; returns +1 (handle towards +y) or -1."""
        T_pot = gt.object_pose("teapot")
        grip = gt.part_position("teapot", "handle_grip")
        pot_yaw = float(np.arctan2(T_pot[1, 0], T_pot[0, 0]))
        # fingers close along the pot's y across the handle bar; the hand leans towards the pot
        R_grasp = rot_z(pot_yaw) @ rot_y(GRASP_TILT) @ np.diag([1.0, -1.0, -1.0])
        back_off = grip - R_grasp[:, 2] * 0.07
        scripted.move_to(env, pose(R_grasp, back_off + [0.0, 0.0, 0.08]), gripper=scripted.OPEN)
        scripted.move_to(env, pose(R_grasp, back_off), speed=0.15)
        scripted.move_to(env, pose(R_grasp, grip), speed=0.08)
        scripted.set_gripper(env, scripted.CLOSED, 0.8)
        scripted.lift(env, 0.10, speed=0.1)
        return 1.0 if T_pot[1, 0] >= 0.0 else -1.0

    @staticmethod
    def _pour_path(mouth_local: np.ndarray, side: float, cup_rim: np.ndarray) -> list[np.ndarray]:
        """Teapot poses tilting it about world x with its spout mouth above the cup.

        The upright pot starts with its bottom ``BOTTOM_START_ABOVE_RIM`` above the rim; its mouth
        comes down to ``MOUTH_ABOVE_RIM`` between the tilts of ``DESCENT_DEG`` and then stays put
        while the pot turns about it."""
        R0 = rot_z(side * np.pi / 2.0)  # handle along side * y, spout towards the cup
        n = max(2, int(round(POUR_SECONDS / scripted.WAYPOINT_SECONDS)))
        path = []
        for i in range(n + 1):
            s = i / n
            s = 3 * s**2 - 2 * s**3
            angle = s * POUR_ANGLE
            height = _mouth_height(angle, mouth_local[2])
            mouth = cup_rim + np.array([0.0, side * MOUTH_BACK, height])
            R = rot_x(side * angle) @ R0
            path.append(pose(R, mouth - R @ mouth_local))
        return path


def _mouth_height(angle: float, mouth_z_in_pot: float) -> float:
    """Height of the spout mouth above the cup rim at tilt ``angle`` (see ``_pour_path``)."""
    start = mouth_z_in_pot + BOTTOM_START_ABOVE_RIM
    lo, hi = np.radians(DESCENT_DEG[0]), np.radians(DESCENT_DEG[1])
    descent = float(np.clip((angle - lo) / (hi - lo), 0.0, 1.0))
    return start + descent * (MOUTH_ABOVE_RIM - start)

