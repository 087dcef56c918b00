"""What each task's stages should choose, in the simulator's named parts: the evaluation's answer key.

Evaluation code, allowed to know the tasks (method code never is): per task, per stage of the expected plan
(sim/tasks/*.py ``expected_stages``), which ground-truth part(s) the active and passive interaction points
should be near, which direction each primitive should have, and the articulated motion. Part names and
conventions are the task modules' (their docstrings): the drawer slides along the cabinet's +x, the laptop
lid turns about the y axis of part ``hinge`` (positive opens), the jar lid twists about the jar's +z
(positive opens), a button's cap goes down along -z. Grasp approaches are the ones the oracles use (what is
proven to work in this simulator), judged with a loose tolerance because solve picks the final grasp.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

# ------------------------------------------------------------------ targets


@dataclass(frozen=True)
class Part:
    """The position of one named part (site) of a ground-truth object."""

    object: str
    part: str


@dataclass(frozen=True)
class Segment:
    """The points between two named parts, from fraction ``t0`` to ``t1`` of the way from ``a`` to ``b``
    (anywhere along a stick's shaft, the half of a lid from its middle to its free edge)."""

    object: str
    a: str
    b: str
    t0: float = 0.0
    t1: float = 1.0


PointTarget = Part | Segment


@dataclass(frozen=True)
class Axis:
    """A signed column of a ground-truth frame: the object's (``part`` None) or a part's. ``line``: only the
    line counts, not its sense (a hinge axis whose sense the motion's travel carries)."""

    object: str
    column: int
    sign: float = 1.0
    part: str | None = None
    line: bool = False


@dataclass(frozen=True)
class Stick:
    """A long object's axis pointing from its lower end (the one that goes in first) to its other end;
    ``ends`` maps each acceptable lower end to its opposite (both ends of a pen are acceptable)."""

    object: str
    ends: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Approach:
    """A grasp approach direction (the TCP's z) in the object's frame, as the task's oracle grasps."""

    object: str
    v_object: tuple[float, float, float]


DirectionTarget = Axis | Stick | Approach


@dataclass(frozen=True)
class Motion:
    """An articulated stage's motion: ``direction`` is the translation (line) or the right-hand rotation
    vector (hinge, turn) of the motion in its opening/closing sense; ``through`` a part on the axis."""

    type: Literal["line", "hinge", "turn"]
    direction: Axis
    through: Part | None = None


@dataclass(frozen=True)
class StageTruth:
    action: str
    active_points: tuple[PointTarget, ...] = ()
    passive_points: tuple[PointTarget, ...] = ()
    active_direction: DirectionTarget | None = None
    passive_direction: DirectionTarget | None = None
    motion: Motion | None = None

    @property
    def kind(self) -> Literal["grasp", "object", "articulated"]:
        if self.motion is not None:
            return "articulated"
        return "grasp" if self.action == "grasp" else "object"


# ------------------------------------------------------------------ the answer key

DOWN = (0.0, 0.0, -1.0)
# pour_tea's oracle: the hand tilted 50 degrees from vertical towards the pot (its handle is on +x)
TEAPOT_HANDLE_APPROACH = (-float(np.sin(np.radians(50.0))), 0.0, -float(np.cos(np.radians(50.0))))


def _up(obj: str) -> Axis:
    return Axis(obj, 2)


def _grasp(obj: str, *points: PointTarget, approach: tuple[float, float, float] = DOWN) -> StageTruth:
    return StageTruth("grasp", passive_points=points, passive_direction=Approach(obj, approach))


TRUTH: dict[str, tuple[StageTruth, ...]] = {
    "pour_tea": (
        _grasp("teapot", Part("teapot", "handle"), Part("teapot", "handle_grip"), approach=TEAPOT_HANDLE_APPROACH),
        StageTruth("pour", (Part("teapot", "spout"),), (Part("cup", "rim"),), _up("teapot"), _up("cup")),
    ),
    "insert_flower": (
        # anywhere on the stem from its middle up to the head leaves the lower end free to go in
        _grasp("flower", Segment("flower", "stem_end", "stem_top", 0.4, 1.0), Part("flower", "grasp")),
        StageTruth("insert", (Part("flower", "stem_end"),), (Part("vase", "rim"),),
                   Stick("flower", (("stem_end", "stem_top"),)), _up("vase")),
    ),
    "insert_pen": (
        _grasp("pen", Segment("pen", "grasp_back", "grasp_tip")),
        StageTruth("insert", (Part("pen", "tip"), Part("pen", "back")), (Part("holder", "rim"),),
                   Stick("pen", (("tip", "back"), ("back", "tip"))), _up("holder")),
    ),
    "recycle_battery": (
        _grasp("battery", Part("battery", "center"), Part("battery", "top")),
        # a place has no angle term: only the bin's up (the distance is along it) matters
        StageTruth("place", (Part("battery", "center"),), (Part("bin", "opening"),), None, _up("bin")),
    ),
    "pick_cup_on_dish": (
        _grasp("cup", Segment("cup", "bottom", "rim")),
        StageTruth("lift", (Part("cup", "bottom"),), (Part("dish", "top"),), _up("cup"), _up("dish")),
    ),
    "fit_lid": (
        _grasp("lid", Part("lid", "knob")),
        StageTruth("fit", (Part("lid", "seat"),), (Part("teapot", "rim"),), _up("lid"), _up("teapot")),
    ),
    "open_drawer": (
        _grasp("cabinet", Part("cabinet", "drawer/handle")),
        StageTruth("pull", passive_points=(Part("cabinet", "drawer/handle"),), passive_direction=Axis("cabinet", 0),
                   motion=Motion("line", Axis("cabinet", 0))),
    ),
    "close_drawer": (
        StageTruth("push", passive_points=(Part("cabinet", "drawer/handle"), Part("cabinet", "drawer/front")),
                   passive_direction=Axis("cabinet", 0), motion=Motion("line", Axis("cabinet", 0, -1.0))),
    ),
    "hammer_button": (
        _grasp("hammer", Segment("hammer", "handle", "handle_end")),
        StageTruth("hammer", (Part("hammer", "face"),), (Part("button", "cap/top"),), _up("hammer"), _up("button")),
    ),
    "press_red_button": (
        StageTruth("press", passive_points=(Part("red_button", "cap/top"),), passive_direction=_up("red_button"),
                   motion=Motion("line", Axis("red_button", 2, -1.0))),
    ),
    "close_laptop": (
        # the oracle pushes the outer cover near the free edge: from the lid's middle to its edge; the
        # contact's direction is the cover's outward normal (the lid frame's +z), the hinge is the motion's
        StageTruth("push", passive_points=(Segment("laptop", "lid/cover", "lid/edge"),),
                   passive_direction=Axis("laptop", 2, part="lid/cover"),
                   motion=Motion("hinge", Axis("laptop", 1, -1.0, part="hinge"), Part("laptop", "hinge"))),
    ),
    "open_jar": (
        _grasp("jar", Part("jar", "lid/knob"), Part("jar", "lid/top")),
        StageTruth("rotate", passive_points=(Part("jar", "lid/knob"), Part("jar", "lid/top")),
                   passive_direction=Axis("jar", 2, line=True),
                   motion=Motion("turn", Axis("jar", 2), Part("jar", "mouth"))),
    ),
}


# ------------------------------------------------------------------ resolving against ground_truth.json


def gt_objects(gt: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {o["name"]: o for o in gt["objects"]}


def part_position(gt: dict[str, Any], obj: str, part: str) -> np.ndarray:
    parts = gt_objects(gt)[obj].get("parts") or {}
    if part not in parts:
        raise KeyError(f"ground truth object {obj!r} has no part {part!r} (parts: {', '.join(sorted(parts))})")
    return np.asarray(parts[part]["T_world_part"], float)[:3, 3]


def _frame(gt: dict[str, Any], obj: str, part: str | None) -> np.ndarray:
    o = gt_objects(gt)[obj]
    T = o["parts"][part]["T_world_part"] if part is not None else o["T_world_object"]
    return np.asarray(T, float)


def point_error_m(gt: dict[str, Any], targets: tuple[PointTarget, ...], p_world: np.ndarray) -> tuple[float, str]:
    """Distance of a chosen point to the nearest acceptable target, and which target that was."""
    best: tuple[float, str] = (float("inf"), "")
    for t in targets:
        if isinstance(t, Part):
            q = part_position(gt, t.object, t.part)
            d, name = float(np.linalg.norm(p_world - q)), t.part
        else:
            a, b = part_position(gt, t.object, t.a), part_position(gt, t.object, t.b)
            ab = b - a
            s = float(np.clip((p_world - a) @ ab / max(float(ab @ ab), 1e-12), t.t0, t.t1))
            d, name = float(np.linalg.norm(p_world - (a + s * ab))), f"{t.a}..{t.b}"
        best = min(best, (d, name))
    return best


def axis_vector(gt: dict[str, Any], axis: Axis) -> np.ndarray:
    v = axis.sign * _frame(gt, axis.object, axis.part)[:3, axis.column]
    return v / np.linalg.norm(v)


def expected_direction(gt: dict[str, Any], target: DirectionTarget, active_point: np.ndarray | None
                       ) -> tuple[np.ndarray, bool]:
    """(unit world direction, line) the primitive's direction should have; a stick's depends on which lower
    end the chosen active point is nearest."""
    if isinstance(target, Axis):
        return axis_vector(gt, target), target.line
    if isinstance(target, Approach):
        R = _frame(gt, target.object, None)[:3, :3]
        v = R @ np.asarray(target.v_object, float)
        return v / np.linalg.norm(v), False
    pairs = [(part_position(gt, target.object, lo), part_position(gt, target.object, hi)) for lo, hi in target.ends]
    if active_point is not None:
        pairs.sort(key=lambda pq: float(np.linalg.norm(pq[0] - active_point)))
    lo, hi = pairs[0]
    return (hi - lo) / np.linalg.norm(hi - lo), False
