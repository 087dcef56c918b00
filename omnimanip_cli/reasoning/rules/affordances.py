"""The rules reasoner's answers about interaction primitives, from reasoning/data/affordances.yaml.

- ground_points: the stage's points chosen among the geometric candidates by selectors per action, role and
  part (a name, a kind or a tag), best first;
- caption_directions: each axis captioned from the geometric facts it carries (up, towards the handle, the
  stick's axis), scored by the action's direction selectors;
- propose_constraints: the action's templates filled with the best points and directions, an ordered K_i.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

import yaml

from omnimanip_cli.artifacts.io import sha256_bytes
from omnimanip_cli.reasoning.types import (
    AxisCaption,
    CaptionDirectionsAnswer,
    CaptionDirectionsRequest,
    GroundedPoint,
    GroundPointsAnswer,
    GroundPointsRequest,
    PointCandidateRef,
    PrimitiveRef,
    ProposeConstraintsAnswer,
    ProposeConstraintsRequest,
    ProposedConstraint,
)

UNLISTED_SCORE = 0.1
MAX_PER_TEMPLATE = 5  # constraint variants per template (best points x best directions)


@dataclass(frozen=True)
class Affordances:
    data: dict[str, Any]
    sha256: str

    def point_selectors(self, action: str, role: str, part: str | None) -> list[str]:
        table = self.data.get("points", {}).get(action, {}).get(role, {})
        if part and part in table:
            return list(table[part])
        return list(table.get("default", []))

    def direction_selectors(self, action: str, role: str, part: str | None = None) -> list[str]:
        table = self.data.get("directions", {}).get(action, {}).get(role, [])
        if isinstance(table, dict):  # by the part the stage names, like points
            return list(table.get(part, table.get("default", [])) if part else table.get("default", []))
        return list(table)

    def templates(self, action: str) -> list[dict[str, Any]]:
        return list(self.data.get("constraints", {}).get(action, []))

    def motion(self, action: str, motion_type: str) -> dict[str, Any] | None:
        return self.data.get("motions", {}).get(action, {}).get(motion_type)

    def gripper_contact(self, action: str) -> str:
        return str(self.data.get("gripper_contact", {}).get(action, "tcp"))

    def placement(self, action: str) -> str:
        return str(self.data.get("placement", {}).get(action, "upright"))


@lru_cache(maxsize=1)
def load_affordances() -> Affordances:
    raw = resources.files("omnimanip_cli.reasoning").joinpath("data", "affordances.yaml").read_bytes()
    data = yaml.safe_load(raw)
    if not isinstance(data, dict) or data.get("version") != 1:
        raise RuntimeError("reasoning/data/affordances.yaml: expected a mapping with version 1")
    return Affordances(data, sha256_bytes(raw))


def selector_matches(selector: str, kind: str, name: str, tags: list[str] | frozenset[str]) -> bool:
    what, _, value = selector.partition(":")
    if what == "name":
        return name == value
    if what == "kind":
        return kind == value
    if what == "tag":
        return value in tags
    raise ValueError(f"affordances.yaml: unknown point selector {selector!r} (name:, kind:, tag:)")


def ordered_candidates(selectors: list[str], candidates: list[PointCandidateRef]) -> list[PointCandidateRef]:
    out: list[PointCandidateRef] = []
    for sel in selectors:
        for c in candidates:
            if c not in out and selector_matches(sel, c.kind, c.name, c.tags):
                out.append(c)
    return out


def ground_points_by_rules(request: GroundPointsRequest, aff: Affordances) -> GroundPointsAnswer:
    selectors = aff.point_selectors(request.stage.action, request.role, request.part)
    chosen = ordered_candidates(selectors, request.candidates)
    points = []
    for c in chosen:
        view = next((v for v in request.views if v in c.cells), None)
        if view is None:
            continue  # a candidate no view shows cannot be named by a cell
        points.append(GroundedPoint(name=c.name, view=view, cell=c.cells[view], visible=c.visible, candidate=c.id))
    why = (f"rules: {request.stage.action} {request.role} {request.object}"
           f"{' part ' + request.part if request.part else ''}: selectors {selectors}")
    return GroundPointsAnswer(reasoning=why, points=points)


_CAPTIONS = {"up": "the object's upright axis", "down": "down through its base", "stick": "along the stick, from its "
             "thin end to its thick end", "front": "out of the side that carries the handle", "back": "into the "
             "side that carries the handle", "hinge": "along the hinge line"}


def _caption(facts: list[str]) -> str:
    words = []
    for f in facts:
        if f.startswith("towards:"):
            words.append(f"towards the {f.split(':', 1)[1].replace('_', ' ')}")
        else:
            words.append(_CAPTIONS.get(f, f.replace("_", " ")))
    return "; ".join(words) or "a principal axis with no feature along it"


def caption_directions_by_rules(request: CaptionDirectionsRequest, aff: Affordances) -> CaptionDirectionsAnswer:
    role = "active" if request.stage.active == request.object else "passive"
    selectors = aff.direction_selectors(request.stage.action, role, request.stage.part if role == "passive" else None)
    out = []
    for axis in request.axes:
        score = UNLISTED_SCORE
        for rank, sel in enumerate(selectors):
            if sel in axis.towards:
                score = max(UNLISTED_SCORE, 1.0 - 0.2 * rank)
                break
        out.append(AxisCaption(axis_id=axis.axis_id, caption=_caption(axis.towards), score=round(score, 3)))
    return CaptionDirectionsAnswer(directions=out)


def _best(refs: list[PrimitiveRef], n: int) -> list[PrimitiveRef]:
    return sorted(refs, key=lambda r: -r.score)[:n]


def propose_constraints_by_rules(request: ProposeConstraintsRequest, aff: Affordances) -> ProposeConstraintsAnswer:
    gripper = request.stage.active is None
    out: list[ProposedConstraint] = []
    for t in aff.templates(request.stage.action):
        if t["kind"] not in request.kinds:
            continue
        needs = t.get("needs")
        if needs and not any(needs in r.name.split(",") for r in request.passive_directions):
            continue  # e.g. a hinge arc for an object with no hinge found
        # a gripper's approach (the passive direction) varies too: its K_i would otherwise hold one candidate
        p_dir_refs = _best(request.passive_directions, 2 if gripper else 1)
        d, d_tol = t.get("distance", [None, 0.02])
        angle, a_tol = t.get("angle", [None, 15.0])
        a_points = [None] if gripper else [p.id for p in request.active_points[:3]]
        p_points = [p.id for p in request.passive_points[:3]]
        a_dirs: list[str | None] = [None] if gripper else [r.id for r in _best(request.active_directions, 3)]
        p_dirs: list[str | None] = [r.id for r in p_dir_refs] or [None]
        combos = []
        for i, ap in enumerate(a_points):
            dirs = a_dirs
            if t.get("active_direction") == "from_point" and ap is not None:
                # the direction from the chosen point through the object's centre (a stick's lower end)
                name = next(p.name for p in request.active_points if p.id == ap)
                own = [r.id for r in request.active_directions if f"from:{name}" in r.name.split(",")]
                dirs = own[:1] + [d for d in a_dirs if d not in own[:1]]
            for j, pp in enumerate(p_points):
                for k, ad in enumerate(dirs):
                    for m, pd in enumerate(p_dirs):
                        combos.append((i + j + k + m, i + j, (ap, pp, ad, pd)))
        # best first by the summed ranks, points varied before directions: when RRC refuses a point (a
        # reasoner may rank a wrong one first), the next candidates try the other points
        combos.sort(key=lambda c: (c[0], -c[1]))
        for _, _, (ap, pp, ad, pd) in combos[:MAX_PER_TEMPLATE]:
            out.append(ProposedConstraint(
                kind=t["kind"], active_point=ap, active_direction=ad, passive_point=pp,
                passive_direction=pd, distance_m=d, distance_along=t.get("along", "distance"),
                distance_tolerance_m=float(d_tol), angle_deg=angle if ad is not None or gripper else None,
                angle_tolerance_deg=float(a_tol),
                reason=f"rules template {request.stage.action}/{t['kind']}"))
    return ProposeConstraintsAnswer(constraints=out)
