"""The motion term of an articulated stage, estimated from the perceived geometry and the action's travel rule
(reasoning/data/affordances.yaml ``motions``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from omnimanip_cli.artifacts.models import MotionTerm
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject

KIND_TO_MOTION = {"line_motion": "line", "hinge_arc": "hinge", "axis_turn": "turn"}


class MotionUnknown(ValueError):
    """The geometry does not show what the motion needs (no handle side for a drawer, no hinge for a lid)."""


def _travel(rule: dict[str, Any], obj: PerceivedObject) -> tuple[float, str]:
    parts = obj.parts
    assert parts is not None
    kind = rule.get("rule", "value")
    if kind == "value":
        return float(rule["value"]), f"{rule['value']} by default"
    if kind == "front_depth":
        if parts.front_depth is None:
            raise MotionUnknown(f"{obj.label}: no side carrying a handle was found, so its depth is unknown")
        t = float(rule.get("factor", 1.0)) * parts.front_depth
        return t, f"{rule.get('factor', 1.0)} x the body's depth along its front ({100 * parts.front_depth:.1f} cm)"
    if kind == "protrusion":
        if parts.protrusion_depth is None:
            raise MotionUnknown(f"{obj.label}: no side carrying a handle was found, so nothing sticks out of it")
        t = max(parts.protrusion_depth + float(rule.get("add", 0.0)), float(rule.get("min", 0.0)))
        return t, f"a part sticks out {100 * parts.protrusion_depth:.1f} cm ahead of the body's front"
    if kind == "handle_reach":
        if parts.handle_reach is None:
            raise MotionUnknown(f"{obj.label}: no handle was found, so how far it stands out is unknown")
        t = max(parts.handle_reach - float(rule.get("standoff", 0.0)), float(rule.get("min", 0.0)))
        if rule.get("open_depth") and parts.open_depth is not None:
            # seen from above the open drawer stands on a full-height body: its open inside says how far it is out
            # (measured in 1 cm slices: ``open_add`` pushes on past the slice, against the closed drawer's stop)
            t_open = parts.open_depth + float(rule.get("open_add", 0.0))
            if t_open > t:
                return t_open, (f"the open part behind the front reaches {100 * parts.open_depth:.1f} cm back, plus "
                                f"{100 * float(rule.get('open_add', 0.0)):.1f} (the handle stands only "
                                f"{100 * parts.handle_reach:.1f} cm out)")
        return t, (f"the handle stands {100 * parts.handle_reach:.1f} cm out of the body's front, "
                   f"{100 * float(rule.get('standoff', 0.0)):.1f} cm of which is its own standoff")
    if kind in ("hinge_close", "hinge_open"):
        if parts.hinge is None:
            raise MotionUnknown(f"{obj.label}: no hinge was found")
        if kind == "hinge_close":
            return parts.hinge.opening_deg, f"the part is open {parts.hinge.opening_deg:.0f} deg"
        return float(rule.get("value", 60.0)), f"{rule.get('value', 60.0)} deg further open"
    raise ValueError(f"affordances.yaml: unknown travel rule {kind!r}")


def motion_term(kind: str, spec: dict[str, Any] | None, obj: PerceivedObject, contact_world: np.ndarray
                ) -> MotionTerm | None:
    """The world MotionTerm of a constraint of ``kind`` on ``obj`` (None for kinds without motion)."""
    motion = KIND_TO_MOTION.get(kind)
    if motion is None:
        return None
    if spec is None:
        raise MotionUnknown(f"affordances.yaml names no {motion} motion for this action")
    parts = obj.parts
    assert parts is not None
    travel, why = _travel(spec.get("travel", {"rule": "value", "value": 0.0}), obj)
    up = obj.dir_to_world([0.0, 0.0, 1.0])
    if motion == "hinge":
        if parts.hinge is None:
            raise MotionUnknown(f"{obj.label}: no hinge was found")
        h = parts.hinge
        axis = obj.dir_to_world(h.axis)
        rule = spec.get("travel", {}).get("rule")
        sense = h.closing_sense if rule == "hinge_close" else -h.closing_sense
        return MotionTerm(type="hinge", origin=obj.to_world(h.origin).tolist(), axis=axis.tolist(),
                          travel=float(sense * travel), estimated_from=f"{h.why}; travel: {why}")
    name = spec.get("axis", "up")
    if name in ("up", "down"):
        axis = up if name == "up" else -up
        origin = obj.to_world([0.0, 0.0, 0.0]) if motion == "turn" else contact_world
        if motion == "turn":
            top = parts.get("top_part") or parts.get("top_center")
            if top is not None:
                origin = obj.to_world([top.p[0], top.p[1], 0.0])
        return MotionTerm(type=motion, origin=np.asarray(origin).tolist(), axis=axis.tolist(), travel=float(travel),
                          estimated_from=f"the object's {name} axis; travel: {why}")
    if name in ("front", "back"):
        if parts.front is None:
            raise MotionUnknown(f"{obj.label}: no side carrying a handle was found, so the motion's line is unknown")
        axis = obj.dir_to_world(parts.front if name == "front" else -parts.front)
        return MotionTerm(type=motion, origin=np.asarray(contact_world).tolist(), axis=axis.tolist(),
                          travel=float(travel), estimated_from=f"the normal of the side carrying the handle; "
                          f"travel: {why}")
    raise ValueError(f"affordances.yaml: unknown motion axis {name!r}")
