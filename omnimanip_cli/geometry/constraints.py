"""Evaluating a constraint C = {O_active, O_passive, d, theta} on object poses, in the world frame.

The one definition of what each term means (rrc's checker, solve's losses and the evals all use it):
- distance, along "distance": | |p_a - p_p| - d |; along "passive_direction": |p_a - (p_p + d v_p)|;
- angle: | angle(v_a, v_p) - theta | (degrees).
A primitive of the gripper (object None) lives in the TCP frame: its pose is the TCP pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.artifacts.models import Constraint, Primitive
from omnimanip_cli.geometry.transforms import angle_between


@dataclass(frozen=True)
class WorldPrimitive:
    point: np.ndarray  # (3,) world
    direction: np.ndarray  # (3,) world, unit


@dataclass(frozen=True)
class ConstraintError:
    distance_m: float | None  # None when the constraint has no distance term
    angle_deg: float | None
    met: bool

    def as_dict(self) -> dict[str, float]:
        out: dict[str, float] = {}
        if self.distance_m is not None:
            out["distance_err_cm"] = round(100.0 * self.distance_m, 3)
        if self.angle_deg is not None:
            out["angle_err_deg"] = round(self.angle_deg, 3)
        return out


def to_world(primitive: Primitive, T_world_frame: np.ndarray) -> WorldPrimitive:
    """The primitive's point and direction in the world, given the pose of its frame (object or TCP)."""
    T = np.asarray(T_world_frame, dtype=float)
    v = T[:3, :3] @ np.asarray(primitive.v, float)
    return WorldPrimitive(T[:3, :3] @ np.asarray(primitive.p, float) + T[:3, 3], v / np.linalg.norm(v))


def distance_error(c: Constraint, a: WorldPrimitive, p: WorldPrimitive) -> float | None:
    if c.distance is None:
        return None
    if c.distance.along == "passive_direction":
        return float(np.linalg.norm(a.point - (p.point + c.distance.target * p.direction)))
    return float(abs(np.linalg.norm(a.point - p.point) - c.distance.target))


def angle_error(c: Constraint, a: WorldPrimitive, p: WorldPrimitive) -> float | None:
    if c.angle is None:
        return None
    return float(abs(np.degrees(angle_between(a.direction, p.direction)) - c.angle.target_deg))


def evaluate(c: Constraint, T_world_active: np.ndarray, T_world_passive: np.ndarray) -> ConstraintError:
    """How far the poses are from meeting ``c`` (active pose: the held object's, or the TCP for the gripper)."""
    a, p = to_world(c.active, T_world_active), to_world(c.passive, T_world_passive)
    d, th = distance_error(c, a, p), angle_error(c, a, p)
    met = (d is None or d <= c.distance.tolerance) and (th is None or th <= c.angle.tolerance_deg)  # type: ignore[union-attr]
    return ConstraintError(d, th, bool(met))


def describe(c: Constraint) -> str:
    """The constraint in words, for a reasoner's check question and for logs."""
    who_a = c.active.object or "the gripper"
    a = f"{who_a} {c.active.point or 'TCP'}"
    p = f"{c.passive.object} {c.passive.point or ''}".strip()
    parts = [f"{c.kind}: {a} -> {p}"]
    if c.distance is not None:
        how = "along the passive direction" if c.distance.along == "passive_direction" else "apart"
        parts.append(f"{100 * c.distance.target:.1f} cm {how} (+-{100 * c.distance.tolerance:.1f})")
    if c.angle is not None:
        parts.append(f"{c.active.direction or 'approach axis'} at {c.angle.target_deg:.0f} deg to "
                     f"{c.passive.direction or 'the passive direction'} (+-{c.angle.tolerance_deg:.0f})")
    if c.motion is not None:
        unit = "m" if c.motion.type == "line" else "deg"
        parts.append(f"then {c.motion.type} motion of {c.motion.travel:.3g} {unit}")
    return "; ".join(parts)
