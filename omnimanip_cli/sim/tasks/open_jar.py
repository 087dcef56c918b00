"""open_jar: "open the jar".

Scene: a jar (``jar``) fixed to the table (a welded base: a jar that spins with its lid would make the
task meaningless), its lid the child body ``jar/lid`` on the hinge ``jar/lid/twist`` about the jar
axis (+z of the canonical frame; opening = positive = counter-clockwise seen from above; range 0 (screwed
shut) .. one full turn), with friction loss and damping so it stays where it is turned. A bar knob on
the lid along the jar's +x (the canonical feature) is what the fingers grip top-down. Parts:
``jar/mouth`` (top of the neck, on the axis), ``jar/lid/top`` (lid top centre), ``jar/lid/knob``
(knob centre, x along the knob bar). One to three distractors.
Success: the lid turned at least 120 degrees in the opening sense. The other clause of TASKS.md
("or lifted off") cannot happen here: the hinge is the lid's only degree of freedom.
Oracle: choose which end of the knob to grasp so that the wrist (joint 7, +-2.8973 rad) can turn
the TCP 150 degrees counter-clockwise in one go, grasp the knob top-down, turn, release, lift away.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.robot.panda import JOINT_LIMITS
from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, quat_z
from omnimanip_cli.sim.tasks.base import Task, TaskScene, add_distractors, register_task

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

LID_JOINT = "jar/lid/twist"
OPEN_ANGLE = np.radians(120.0)
TURN_ANGLE = np.radians(150.0)  # what the oracle turns: margin over 120 for slip
JOINT7_RANGE = JOINT_LIMITS[6]  # +-2.8973 rad
LID_FRICTION = 0.3  # N m of friction loss: the lid does not spin freely, the wrist turns it easily
JAR_COLORS = ("white", "teal", "yellow", "green")
LID_COLORS = ("red", "blue", "dark", "orange", "purple")


def build_jar(scale: float, body_rgba: tuple, lid_rgba: tuple) -> tuple[Body, dict[str, float]]:
    """The jar: a body cylinder and a neck (welded to the table), a lid with a bar knob on a hinge."""
    r, h = 0.045 * scale, 0.100 * scale
    neck_r, neck_h = 0.82 * r, 0.012
    lid_r, lid_t, lid_z = 0.88 * r, 0.018, h + 0.004  # the lid's skirt hides the upper neck
    knob = (0.026 * scale, 0.011 * scale, 0.012)  # half extents; 2.2 cm across, well inside 8 cm
    jar = Body("jar")
    jar.cylinder("body", r, h / 2.0, (0, 0, h / 2.0), rgba=body_rgba, density=800.0)
    jar.cylinder("neck", neck_r, neck_h / 2.0, (0, 0, h + neck_h / 2.0), rgba=body_rgba, density=800.0)
    jar.site("mouth", (0, 0, h + neck_h))
    lid = jar.child("lid", pos=(0, 0, lid_z))
    lid.joint("twist", "hinge", (0, 0, 1), (0.0, 2.0 * np.pi),
              damping=0.05, frictionloss=LID_FRICTION)
    lid.cylinder("cap", lid_r, lid_t / 2.0, (0, 0, lid_t / 2.0), rgba=lid_rgba, density=700.0)
    lid.box("knob", knob, (0, 0, lid_t + knob[2]), rgba=lid_rgba, density=700.0)
    lid.site("top", (0, 0, lid_t))
    lid.site("knob", (0, 0, lid_t + knob[2]))
    dims = {"radius": r, "body_height": h, "lid_radius": lid_r, "lid_thickness": lid_t, "lid_z": lid_z,
            "knob_length": 2 * knob[0], "knob_width": 2 * knob[1], "knob_height": 2 * knob[2],
            "height": lid_z + lid_t + 2 * knob[2]}
    return jar, dims


@register_task
class OpenJar(Task):
    id = "open_jar"
    instruction = "open the jar"
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = (
        ("grasp", None, "jar"), ("rotate", None, "jar"),
    )

    def build(self, rng: np.random.Generator) -> TaskScene:
        layout = Layout(rng)
        scale = sample_scale(rng)
        body_color, lid_color = str(rng.choice(JAR_COLORS)), str(rng.choice(LID_COLORS))
        jar, dims = build_jar(scale, COLORS[body_color], COLORS[lid_color])
        spot = layout.place(dims["radius"] + 0.01)
        jar.pos, jar.quat = (spot.x, spot.y, 0.0), quat_z(spot.yaw)
        distractors, distractor_params = add_distractors(layout, rng)
        d = 2 * dims["radius"]
        objects = [SceneObject("jar", "task", "jar", jar, (d, d, dims["height"]), "z2"), *distractors]
        params: dict[str, Any] = {
            "jar": {"x": spot.x, "y": spot.y, "yaw": spot.yaw, "scale": scale, "color": body_color,
                    "lid_color": lid_color, **dims},
            "distractors": distractor_params,
        }
        return TaskScene(objects=objects, params=params)

    def success(self, state: SimState, scene: TaskScene) -> bool:
        return bool(self.diagnostics(state, scene)["lid_angle_deg"] >= np.degrees(OPEN_ANGLE))

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        return {"lid_angle_deg": float(np.degrees(state.joint_value(LID_JOINT))),
                "lid_released": state.is_released("jar")}

    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        T_knob = gt.part_pose("jar", "lid/knob")
        knob_yaw = float(np.arctan2(T_knob[1, 0], T_knob[0, 0]))
        grip_at = T_knob[:3, 3] + [0.0, 0.0, 0.002]  # pads from 3 mm above the lid top to past the knob top
        yaw = _wrist_start_yaw(env, grip_at, knob_yaw)
        scripted.grasp_top_down(env, grip_at, yaw, symmetric=False, approach_height=0.08)
        # turn in three pieces: each slerp stays the short way round (counter-clockwise)
        for k in (1, 2, 3):
            scripted.move_to(env, scripted.down_pose(grip_at, yaw + TURN_ANGLE * k / 3), turn_speed=0.8, settle=0.05)
        scripted.wait(env, 0.2)
        scripted.set_gripper(env, scripted.OPEN, 0.5)
        scripted.move_by(env, (0.0, 0.0, 0.10))


def _wrist_start_yaw(env: SimEnvironment, position: np.ndarray, knob_yaw: float) -> float:
    """The grasp yaw (the knob is symmetric: ``knob_yaw`` or ``knob_yaw + pi``) from which the TCP can
    turn ``TURN_ANGLE`` counter-clockwise within joint 7's range, with the largest margin.

    Each candidate is checked along the path the oracle takes: the short way round from the current
    TCP yaw (both poses point down, so the slerp of ``move_to`` is a turn about z), then the twist,
    solving IK warm-started like ``env.command`` does."""
    T = env.target_pose
    current = float(np.arctan2(T[1, 0], T[0, 0]))
    lo, hi = JOINT7_RANGE
    best, best_margin = None, -np.inf
    for yaw in (knob_yaw, knob_yaw + np.pi):
        yaw = current + float(np.angle(np.exp(1j * (yaw - current))))  # the short-way representative
        path = [current + s * (yaw - current) for s in np.linspace(0.0, 1.0, 9)]
        path += [yaw + s * TURN_ANGLE for s in np.linspace(0.0, 1.0, 11)[1:]]
        q, margin = env.state.arm_q(), np.inf
        try:
            for angle in path:
                q = env.ik.solve(scripted.down_pose(position, angle), q).q
                margin = min(margin, q[6] - lo, hi - q[6])
        except IKError:
            continue
        if margin > best_margin:
            best, best_margin = yaw, margin
    if best is None:
        raise IKError(f"open_jar oracle: no wrist angle turns the lid {np.degrees(TURN_ANGLE):.0f} deg at {position}")
    return best
