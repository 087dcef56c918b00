"""Primitive resampling, our extension of Algorithm 1: the stage's other points and directions.

The paper's refine resamples a direction in a cone around the one checked, so a wrong interaction point, or a
wrong direction far from the right one, which every candidate of K_i may share (the reasoner ranked it first,
or noise moved it), is never recovered. The alternatives to the top candidate swap one primitive at a time:
- points: the object's point candidates that the action's affordance selectors accept (the test the geometric
  checker applies), best first by the reasoner's own point scores (points.json), then in selector order; a
  direction defined by the old point (a stick's "from the lower end through the centre") follows the new one;
- directions: the object's other candidate directions (directions.json), those the action's direction
  selectors name first (in their order), then by the reasoner's score.
The four lists (passive and held object, point and direction) are interleaved, best of each first.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.artifacts.models import Constraint, DirectionsArtifact, Primitive
from omnimanip_cli.geometry.primitives import PointCandidate
from omnimanip_cli.reasoning.primitives.directions import AXIS_VECTORS, direction_facts, facts_of
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject
from omnimanip_cli.reasoning.rules.affordances import Affordances, selector_matches


@dataclass
class DirectionOption:
    """One candidate direction of an object, as directions.json lists it, with its geometric facts."""

    id: str  # '<object>/<key>'
    v: np.ndarray  # canonical, unit
    score: float
    facts: list[str] = field(default_factory=list)


def direction_options(directions: DirectionsArtifact, objects: dict[str, PerceivedObject]
                      ) -> dict[str, list[DirectionOption]]:
    """directions.json per object, the facts of each direction computed once (as primitives computed them)."""
    out: dict[str, list[DirectionOption]] = {}
    for d in directions.directions:
        obj = objects.get(d.object)
        v = np.asarray(d.v_canon, float)
        facts = direction_facts(v, obj.parts, d.id.split("/", 1)[1], d.source) if obj and obj.parts else []
        out.setdefault(d.object, []).append(DirectionOption(d.id, v, d.score, facts))
    return out


def ranked_points(obj: PerceivedObject, selectors: list[str], scores: dict[str, float], exclude: str | None
                  ) -> list[PointCandidate]:
    """``obj``'s candidates that a selector accepts, best first: reasoner score, then selector order."""
    if obj.parts is None:
        return []
    out: list[tuple[float, int, int, PointCandidate]] = []
    for i, cand in enumerate(obj.parts.candidates):
        if f"{obj.label}/{cand.name}" == exclude:
            continue
        order = next((j for j, sel in enumerate(selectors) if selector_matches(sel, cand.kind, cand.name, cand.tags)),
                     None)
        if order is not None:
            out.append((-scores.get(f"{obj.label}/{cand.name}", 0.0), order, i, cand))
    return [c for *_, c in sorted(out, key=lambda t: t[:3])]


def ranked_directions(options: list[DirectionOption], selectors: list[str], exclude: np.ndarray
                      ) -> list[DirectionOption]:
    """An object's other directions, best first: those a selector names (selector order), then reasoner score."""
    out: list[tuple[int, float, int, DirectionOption]] = []
    for i, d in enumerate(options):
        if float(np.dot(d.v, exclude)) > 0.999:
            continue
        order = next((j for j, sel in enumerate(selectors) if sel in d.facts), len(selectors))
        out.append((order, -d.score, i, d))
    return [d for *_, d in sorted(out, key=lambda t: t[:3])]


def _direction_for(prim: Primitive, obj: PerceivedObject, old: PointCandidate | None, new: PointCandidate
                   ) -> tuple[list[float], str | None]:
    """The primitive's direction, or, when it pointed from the old point through the centre, the signed axis
    that points from the new one."""
    v = np.asarray(prim.v, float)
    if obj.parts is None or old is None or f"from:{old.name}" not in facts_of(v, obj.parts):
        return list(prim.v), prim.direction
    for key, axis in AXIS_VECTORS.items():
        a = np.asarray(axis, float)
        if f"from:{new.name}" in facts_of(a, obj.parts):
            return a.tolist(), f"{obj.label}/{key}"
    return list(prim.v), prim.direction


def _with_point(c: Constraint, role: str, obj: PerceivedObject, new: PointCandidate) -> Constraint:
    prim: Primitive = getattr(c, role)
    old = obj.parts.get(prim.point.split("/", 1)[1]) if obj.parts is not None and prim.point else None
    update: dict[str, object] = {"point": f"{obj.label}/{new.name}", "p": np.round(new.p, 5).tolist()}
    if role == "active":
        v, did = _direction_for(prim, obj, old, new)
        update.update(v=v, direction=did)
    return c.model_copy(update={role: prim.model_copy(update=update),
                                "provenance": f"rrc resample of {c.id}: {role} point {new.name}"})


def _with_direction(c: Constraint, role: str, d: DirectionOption) -> Constraint:
    prim: Primitive = getattr(c, role)
    v = (np.asarray(d.v, float) / np.linalg.norm(d.v)).round(6).tolist()
    return c.model_copy(update={role: prim.model_copy(update={"v": v, "direction": d.id}),
                                "provenance": f"rrc resample of {c.id}: {role} direction {d.id}"})


def primitive_alternatives(c: Constraint, action: str, part: str | None, passive: PerceivedObject,
                           active: PerceivedObject | None, aff: Affordances, point_scores: dict[str, float],
                           directions: dict[str, list[DirectionOption]]) -> list[Constraint]:
    """``c`` with one primitive swapped (a point the action accepts, another direction), best first."""
    lists: list[list[Constraint]] = []
    for role, obj in (("passive", passive), ("active", active)):
        prim: Primitive = getattr(c, role)
        if obj is None or prim.object is None:
            continue
        selectors = aff.point_selectors(action, role, part if role == "passive" else None)
        lists.append([_with_point(c, role, obj, p) for p in ranked_points(obj, selectors, point_scores, prim.point)])
    gripper = c.active.object is None
    for role, obj in (("passive", passive), ("active", active)):
        prim = getattr(c, role)
        if obj is None or prim.object is None or (role == "passive" and c.angle is None and not gripper):
            continue  # a passive direction that no term uses changes nothing
        selectors = aff.direction_selectors(action, role, part if role == "passive" else None)
        options = ranked_directions(directions.get(obj.label, []), selectors, np.asarray(prim.v, float))
        lists.append([_with_direction(c, role, d) for d in options])
    out: list[Constraint] = []
    for i in range(max((len(r) for r in lists), default=0)):
        out += [r[i] for r in lists if i < len(r)]
    return [x.model_copy(update={"id": f"{c.id}-a{j}"}) for j, x in enumerate(out)]
