"""close_laptop: "close the lid of the laptop".

Scene: a fixed laptop (``laptop``): a base slab and a lid on the hinge joint ``laptop/hinge`` (0 =
closed, positive opens), lid open 90 to 120 degrees, one to three distractors. Canonical frame:
origin at the bottom centre of the base, +z up, +x towards the hinge side; the hinge side faces the
robot, so the open screen leans towards it and the lid closes away from it. The hinge is stiff
(friction above the lid's own weight torque), so the lid stays where it is pushed, like a real one.
Named parts (sites): ``laptop/hinge`` (on the hinge axis), ``laptop/keyboard`` (base top centre),
``laptop/lid/edge`` (free edge centre), ``laptop/lid/cover`` (outer face centre), ``laptop/lid/screen``.
Success: lid angle under 10 degrees.
Oracle: closed fingers come down behind the lid's outer cover (robot side) near its free edge and
sweep along the arc the lid turns on, pushing it down onto the base, then lift away.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, quat_z
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

NAME = "laptop"
HINGE_JOINT = f"{NAME}/hinge"
CLOSED_BELOW = np.radians(10.0)  # TASKS.md
START_ANGLE = (np.radians(90.0), np.radians(120.0))  # TASKS.md
HINGE_LIMIT = np.radians(135.0)
# Placement: base centre distance from the robot and bearing; hinge side towards the robot +- jitter.
CENTRE_DISTANCE = (0.55, 0.61)
BEARING = (-0.30, 0.30)
YAW_JITTER = np.radians(20.0)
HINGE_FRICTION_MARGIN = 1.6  # hinge frictionloss / the lid's largest weight torque (at 120 degrees)
LID_DENSITY = 1200.0
# Default (soft) dry friction let the lid creep open 1 degree a second under its weight; this holds it
# (0.02 degrees a second measured).
STIFF_FRICTION = {"solreffriction": "0.004 1", "solimpfriction": "0.99 0.999 0.001"}

# The closed fingers seen from the side (TCP frame, x along the lid's normal plane, z = approach):
FINGER_HALF_X = 0.01
FINGER_BELOW_TCP = scripted.PAD_HALF_HEIGHT  # fingertips past the TCP
FINGER_ABOVE_TCP = 0.045  # finger base above the TCP
SWEEP_STEP = np.radians(4.0)
SWEEP_SPEED = 0.10


@dataclass(frozen=True)
class LaptopDims:
    depth: float  # base, x
    width: float  # y
    base_height: float
    lid_length: float  # hinge axis to the free edge
    lid_thickness: float
    hinge_x: float  # hinge axis position in the canonical frame

    def to_json(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.__dict__.items()}


def laptop_dims(scale: float) -> LaptopDims:
    depth = 0.22 * scale
    return LaptopDims(depth=depth, width=0.30 * scale, base_height=0.018, lid_length=depth - 0.008,
                      lid_thickness=0.008, hinge_x=depth / 2 - 0.008)


def lid_weight_torque(dims: LaptopDims, angle: float) -> float:
    mass = dims.lid_length * dims.width * dims.lid_thickness * LID_DENSITY
    return float(mass * 9.81 * dims.lid_length / 2 * abs(np.cos(angle)))


def laptop_body(dims: LaptopDims, shell_rgba: tuple, frictionloss: float) -> Body:
    """Base and hinged lid in the canonical frame; the lid at angle 0 lies on the base."""
    body = Body(NAME)
    hb = dims.base_height
    body.box("base", (dims.depth / 2, dims.width / 2, hb / 2), (0, 0, hb / 2), rgba=shell_rgba, density=900.0)
    body.box("keys", (dims.depth * 0.2, dims.width * 0.42, 0.0006), (-dims.depth * 0.02, 0, hb), rgba=COLORS["dark"],
             collide=False)
    body.box("touchpad", (dims.depth * 0.1, dims.width * 0.14, 0.0006), (-dims.depth * 0.35, 0, hb),
             rgba=COLORS["grey"], collide=False)
    body.site("keyboard", (0, 0, hb))
    body.site("hinge", (dims.hinge_x, 0, hb))

    # the base is fixed: the world builder excludes base-lid contacts (the hinge limit at 0 is the closed stop)
    lid = body.child("lid", pos=(dims.hinge_x, 0, hb))
    # named laptop/hinge (the object's joint, not laptop/lid/...); +y turns the lid up
    lid.joint("hinge", "hinge", (0, 1, 0), (0.0, HINGE_LIMIT), damping=0.3, frictionloss=frictionloss,
              armature=0.005, object_joint=True, **STIFF_FRICTION)
    L, t = dims.lid_length, dims.lid_thickness
    lid.box("shell", (L / 2, dims.width / 2, t / 2), (-L / 2, 0, t / 2), rgba=shell_rgba, density=LID_DENSITY)
    lid.box("display", (L / 2 - 0.01, dims.width / 2 - 0.01, 0.0006), (-L / 2, 0, -0.0004),
            rgba=(0.05, 0.1, 0.2, 1.0), collide=False)
    lid.site("edge", (-L, 0, t / 2))
    lid.site("cover", (-L / 2, 0, t))
    lid.site("screen", (-L / 2, 0, 0))
    return body


def _finger_support(angle: float) -> float:
    """How far the closed fingers reach from the TCP towards a lid at ``angle`` (along minus its normal)."""
    up = np.cos(angle) < 0.0  # past vertical the cover faces down: the finger base is the nearest part
    return float(FINGER_HALF_X * np.sin(angle) + (FINGER_ABOVE_TCP if up else FINGER_BELOW_TCP) * abs(np.cos(angle)))


@register_task
class CloseLaptop(Task):
    id = "close_laptop"
    instruction = "close the lid of the laptop"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (("push", None, "laptop"),)

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        scale = sample_scale(rng)
        dims = laptop_dims(scale)
        distance, bearing = float(rng.uniform(*CENTRE_DISTANCE)), float(rng.uniform(*BEARING))
        yaw = float(bearing + np.pi + rng.uniform(-YAW_JITTER, YAW_JITTER))  # hinge side towards the robot
        angle = float(rng.uniform(*START_ANGLE))
        shell = str(rng.choice(["grey", "dark", "white"]))
        frictionloss = HINGE_FRICTION_MARGIN * lid_weight_torque(dims, START_ANGLE[1])
        x, y = distance * np.cos(bearing), distance * np.sin(bearing)
        body = laptop_body(dims, COLORS[shell], frictionloss)
        body.pos, body.quat = (x, y, 0.0), quat_z(yaw)
        # keep distractors off the laptop and out of the hand's way in front of the open lid
        centre, front = np.array([x, y]), np.array([np.cos(yaw), np.sin(yaw)])
        layout.reserve(centre, float(np.hypot(dims.depth, dims.width)) / 2)
        layout.reserve(centre + (dims.depth / 2 + 0.06) * front, dims.width / 2)

        distractors, distractor_params = add_distractors(layout, rng)
        extents = (dims.depth, dims.width, dims.base_height + dims.lid_length)
        objects = [SceneObject(NAME, "task", "laptop", body, extents, "none"), *distractors]
        params: dict[str, Any] = {
            "laptop": {"x": float(x), "y": float(y), "yaw": yaw, "scale": scale, "color": shell,
                       "hinge_frictionloss": frictionloss, "initial_angle": angle, **dims.to_json()},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params, initial_joints={HINGE_JOINT: angle})

    def success(self, state: SimState, scene: TaskScene) -> bool:
        return bool(state.joint_value(HINGE_JOINT) < CLOSED_BELOW)

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        return {"lid_angle_deg": float(np.degrees(state.joint_value(HINGE_JOINT)))}

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        dims = gt.params[NAME]
        T_hinge = gt.part_pose(NAME, "hinge")
        hinge, out, up = T_hinge[:3, 3], T_hinge[:3, 0], T_hinge[:3, 2]  # out: canonical +x (robot side)
        yaw = scripted.nearest_yaw(env, float(np.arctan2(out[1], out[0])))  # fingers close along the hinge
        radius = dims["lid_length"] - 0.03
        thickness = dims["lid_thickness"]

        def tcp_at(angle: float, gap: float) -> np.ndarray:
            """TCP with the fingers ``gap`` off the cover of a lid at ``angle``, ``radius`` from the hinge."""
            along = -np.cos(angle) * out + np.sin(angle) * up
            normal = np.sin(angle) * out + np.cos(angle) * up
            offset = thickness + _finger_support(angle) + gap
            return scripted.down_pose(hinge + radius * along + offset * normal, yaw)

        start = gt.joint_value(HINGE_JOINT) + np.radians(15.0)
        first = tcp_at(start, 0.01)
        above = first.copy()
        above[2, 3] += 0.10
        scripted.move_to(env, above, gripper=scripted.CLOSED)
        scripted.move_to(env, first, speed=0.12)
        # the lid turns ahead of the fingers; they end 3 mm into the closed lid, pressing it shut
        for angle in np.arange(start - SWEEP_STEP, 0.0, -SWEEP_STEP):
            scripted.move_to(env, tcp_at(float(angle), -0.002), speed=SWEEP_SPEED, settle=0.0)
        scripted.move_to(env, tcp_at(0.0, -0.003), speed=SWEEP_SPEED)
        scripted.lift(env, 0.10)
