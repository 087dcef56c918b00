"""The cabinet with one drawer that ``open_drawer`` and ``close_drawer`` share: builder, placement, grasp.

Canonical frame (the root body ``cabinet``): origin at the bottom centre, +z up, +x out of the drawer
front. The drawer is the top slot of a low carcass, on the prismatic joint ``cabinet/drawer_slide``
(0 = closed, ``travel`` = fully open, positive pulls it out along +x). A horizontal bar handle stands
5 cm off the drawer front, 2.5 cm below the cabinet top, so that a top-down hand can straddle it with
one finger between bar and front while its palm passes above the cabinet top (SIM-NOTES: a bar
3.5 cm off the front made a horizontally approaching hand hit the cabinet; top-down avoids that).

Named parts (sites): ``cabinet/top`` (top surface centre), ``cabinet/drawer/handle`` (bar centre),
``cabinet/drawer/front`` (outer face centre of the drawer front), ``cabinet/drawer/opening`` and
``cabinet/drawer/bottom`` (the drawer box). Drawer and carcass never collide (the world builder
excludes the pair, the carcass being fixed): the slide joint carries the drawer and its limits are
the stops.

The cabinet is fixed (no free joint) and placed beyond the layout workspace, its front facing the
robot, so that the handle moves inside the workspace (about 0.35 .. 0.62 m from the base) as the drawer opens.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.layout import Layout
from omnimanip_cli.sim.objects import COLORS, STIFF_CONTACT, Body, SceneObject, add_bar_handle, quat_z

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.state import SimState
    from omnimanip_cli.sim.tasks.base import TaskScene

NAME = "cabinet"
# Distractors may stand a little wider than the default workspace: the open drawer takes its middle.
DISTRACTOR_Y = (-0.34, 0.34)
SLIDE_JOINT = f"{NAME}/drawer_slide"
HANDLE_PART = "drawer/handle"

PANEL = 0.012  # carcass panel thickness
FRONT_THICKNESS = 0.014
HANDLE_STANDOFF = 0.05  # bar centre in front of the drawer front (room for one open finger)
HANDLE_RADIUS = 0.008
HANDLE_BELOW_TOP = 0.025  # the palm (4.7 cm above the TCP) then clears the cabinet top by 2 cm
# Reach: cabinet centre distance from the robot base, bearing, and the yaw jitter of its front.
CENTRE_DISTANCE = (0.74, 0.80)
BEARING = (-0.18, 0.18)  # rad
YAW_JITTER = np.radians(15.0)
# SIM-NOTES: damping 10 to 100 and frictionloss 2 to 20 behaved; keep the pull force well under 40 N.
DAMPING = (15.0, 40.0)
FRICTIONLOSS = (2.0, 8.0)


@dataclass(frozen=True)
class CabinetDims:
    depth: float  # x, carcass
    width: float  # y
    height: float  # z
    drawer_height: float  # the drawer front's height (top slot)
    travel: float  # slide range, metres
    handle_length: float
    handle_z: float  # bar centre height in the canonical frame

    def to_json(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.__dict__.items()}


def cabinet_dims(scale: float) -> CabinetDims:
    depth, width, height = 0.28 * scale, 0.28 * scale, 0.20 * scale
    drawer_height = 0.085 * scale
    return CabinetDims(
        depth=depth, width=width, height=height, drawer_height=drawer_height,
        travel=0.62 * depth, handle_length=0.11 * scale, handle_z=height - HANDLE_BELOW_TOP,
    )


def cabinet_body(dims: CabinetDims, carcass_rgba: tuple, drawer_rgba: tuple, damping: float,
                 frictionloss: float) -> Body:
    """The carcass (fixed) and its drawer on a slide joint, in the canonical frame."""
    d, w, h, t = dims.depth / 2.0, dims.width / 2.0, dims.height, PANEL
    slot_bottom = h - dims.drawer_height
    body = Body(NAME)
    body.box("bottom", (d, w, t / 2), (0, 0, t / 2), rgba=carcass_rgba)
    body.box("top", (d, w, t / 2), (0, 0, h - t / 2), rgba=carcass_rgba)
    for tag, sign in (("side_left", 1.0), ("side_right", -1.0)):
        body.box(tag, (d, t / 2, h / 2), (0, sign * (w - t / 2), h / 2), rgba=carcass_rgba)
    body.box("back", (t / 2, w - t, h / 2), (-d + t / 2, 0, h / 2), rgba=carcass_rgba)
    # the cupboard front below the drawer and the shelf the drawer runs over
    body.box("lower_front", (t / 2, w - t, (slot_bottom - t) / 2), (d - t / 2, 0, (slot_bottom + t) / 2),
             rgba=carcass_rgba)
    body.box("shelf", (d - t, w - t, t / 2), (0, 0, slot_bottom - t / 2), rgba=carcass_rgba)
    body.site("top", (0, 0, h))

    drawer = body.child("drawer")
    # named cabinet/drawer_slide (the object's joint), not cabinet/drawer/...
    drawer.joint("drawer_slide", "slide", (1, 0, 0), (0.0, dims.travel), damping=damping,
                 frictionloss=frictionloss, object_joint=True)
    # drawer box: floor and four walls inside the slot, front plate overlaying the carcass front
    wall, clear = 0.008, 0.004
    bx0, bx1 = -d + t + clear, d  # back and front of the box, x
    by = w - t - clear
    z0, z1 = slot_bottom + clear, h - t - clear
    cx, hx = (bx0 + bx1) / 2, (bx1 - bx0) / 2
    drawer.box("floor", (hx, by, wall / 2), (cx, 0, z0 + wall / 2), rgba=drawer_rgba, density=400.0)
    wz = (z1 - z0 - wall) / 2
    wc = z0 + wall + wz
    drawer.box("wall_back", (wall / 2, by, wz), (bx0 + wall / 2, 0, wc), rgba=drawer_rgba, density=400.0)
    drawer.box("wall_front", (wall / 2, by, wz), (bx1 - wall / 2, 0, wc), rgba=drawer_rgba, density=400.0)
    for tag, sign in (("wall_left", 1.0), ("wall_right", -1.0)):
        drawer.box(tag, (hx - wall, wall / 2, wz), (cx, sign * (by - wall / 2), wc), rgba=drawer_rgba, density=400.0)
    f = FRONT_THICKNESS / 2
    drawer.box("front", (f, w, dims.drawer_height / 2), (d + f, 0, slot_bottom + dims.drawer_height / 2),
               rgba=drawer_rgba, density=400.0)
    drawer.site("front", (d + 2 * f, 0, slot_bottom + dims.drawer_height / 2))
    drawer.site("opening", (cx, 0, z1))
    drawer.site("bottom", (cx, 0, z0 + wall))
    # a horizontal bar on two posts; stiff contact: the 40 N squeeze must not sink the pads into it
    add_bar_handle(drawer, "handle", (d + 2 * f, 0, dims.handle_z), dims.handle_length, HANDLE_RADIUS,
                   HANDLE_STANDOFF, "y", COLORS["grey"], density=800.0, contact=STIFF_CONTACT)
    return body


def build_cabinet(rng: np.random.Generator, layout: Layout, scale: float) -> tuple[SceneObject, dict[str, Any]]:
    """A cabinet facing the robot at a seeded bearing and yaw; reserves its footprint and the drawer's path."""
    dims = cabinet_dims(scale)
    distance, bearing = float(rng.uniform(*CENTRE_DISTANCE)), float(rng.uniform(*BEARING))
    yaw = float(bearing + np.pi + rng.uniform(-YAW_JITTER, YAW_JITTER))  # canonical +x towards the robot
    damping, frictionloss = float(rng.uniform(*DAMPING)), float(rng.uniform(*FRICTIONLOSS))
    carcass, drawer = ("white", "brown") if rng.uniform() < 0.5 else ("grey", "white")
    x, y = distance * np.cos(bearing), distance * np.sin(bearing)
    body = cabinet_body(dims, COLORS[carcass], COLORS[drawer], damping, frictionloss)
    body.pos, body.quat = (x, y, 0.0), quat_z(yaw)

    # keep distractors off the carcass and out of the open drawer and the hand's path
    front = np.array([np.cos(yaw), np.sin(yaw)])
    centre = np.array([x, y])
    layout.reserve(centre, float(np.hypot(dims.depth, dims.width)) / 2)
    reach = dims.depth / 2 + HANDLE_STANDOFF + dims.travel + 0.04
    for s in np.linspace(dims.depth / 2, reach, 5):
        layout.reserve(centre + s * front, dims.width / 2)

    extents = (dims.depth + FRONT_THICKNESS + HANDLE_STANDOFF + HANDLE_RADIUS, dims.width, dims.height)
    obj = SceneObject(NAME, "task", "cabinet", body, extents, "none")
    params = {"x": float(x), "y": float(y), "yaw": yaw, "scale": scale, "carcass_color": carcass,
              "drawer_color": drawer, "damping": damping, "frictionloss": frictionloss, **dims.to_json()}
    return obj, params


def cabinet_yaw(T_cabinet: np.ndarray) -> float:
    """Yaw of the canonical +x axis (out of the drawer front) in the world."""
    return float(np.arctan2(T_cabinet[1, 0], T_cabinet[0, 0]))


def open_fraction(joint_value: float, travel: float) -> float:
    return float(joint_value / travel)


def drawer_diagnostics(state: SimState, scene: TaskScene) -> dict[str, Any]:
    """The drawer's opening (m), its travel and the open fraction: what both drawer predicates read."""
    travel = scene.params[NAME]["travel"]
    q = state.joint_value(SLIDE_JOINT)
    return {"drawer_opening": q, "travel": travel, "open_fraction": open_fraction(q, travel)}


def handle_grasp_pose(env: SimEnvironment, handle: np.ndarray, yaw: float) -> np.ndarray:
    """Top-down TCP pose straddling the bar: fingers close along the drawer axis (TCP x along the bar)."""
    return scripted.down_pose(handle, scripted.nearest_yaw(env, yaw + np.pi / 2))
