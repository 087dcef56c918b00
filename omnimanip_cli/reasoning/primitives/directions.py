"""Candidate interaction directions of an object and the geometric facts each carries (paper 3.2).

principal_axes: the six signed canonical axes, the primary (up) first; uniform: N directions spread evenly on
the sphere (a Fibonacci lattice), the paper's Table 3 ablation. Part directions (a handle side's normal, a
hinge line) join both. Facts are what the geometry says a direction points along: "up", "down",
"towards:<candidate>" (and its tags), "from:<candidate>" (from it through the centre: the way up when that
candidate is the lower end), "stick", "front", "back", "hinge", "outward" (out of a plate's outer face).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.geometry.primitives import ObjectParts

AXIS_IDS = ("+z", "-z", "+x", "-x", "+y", "-y")
AXIS_VECTORS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}
TOWARDS_COS = 0.8  # a candidate lies along a direction when the angle from the centre is under ~37 degrees
FACT_COS = 0.94  # a sampled direction carries a fact (up, stick, front) within ~20 degrees of it


@dataclass
class DirectionCandidate:
    key: str  # '+z', 'u3', 'front', 'hinge'
    v: np.ndarray  # canonical, unit
    source: str  # principal_axes | uniform | part
    facts: list[str] = field(default_factory=list)


HANDLE_APPROACH_DEG = 50.0  # a handle is grasped from outside with the hand leaning this far from vertical


def handle_approach(outward: np.ndarray) -> np.ndarray:
    """The approach onto a handle from outside it: down, leaning towards the body (the handle's outward normal
    reversed) by HANDLE_APPROACH_DEG; fingers then close across the bar."""
    a = np.radians(HANDLE_APPROACH_DEG)
    v = np.cos(a) * np.array([0.0, 0.0, -1.0]) - np.sin(a) * np.asarray(outward, float)
    return v / np.linalg.norm(v)


def uniform_directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly on the sphere (Fibonacci lattice), deterministic."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = np.pi * (3.0 - np.sqrt(5.0)) * k
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _named_facts(parts: ObjectParts) -> list[tuple[str, np.ndarray]]:
    """Directions the geometry names: up, down, the stick's axis, the handle side, the hinge."""
    out = [("up", np.array([0.0, 0.0, 1.0])), ("down", np.array([0.0, 0.0, -1.0]))]
    if parts.long_axis is not None:
        out.append(("stick", parts.long_axis))
    if parts.front is not None:
        out += [("front", parts.front), ("back", -parts.front)]
    handle = parts.get("handle")
    if handle is not None and handle.normal is not None and "stick" not in handle.tags and not parts.boxy:
        out.append(("handle_approach", handle_approach(handle.normal)))
    if parts.hinge is not None:
        out.append(("hinge", parts.hinge.axis))
        panel = parts.get("panel_push")
        if panel is not None and panel.normal is not None:
            out.append(("outward", panel.normal))
    return out


def facts_of(v: np.ndarray, parts: ObjectParts, exact: dict[str, np.ndarray] | None = None) -> list[str]:
    v = v / np.linalg.norm(v)
    facts = [name for name, d in _named_facts(parts) if float(v @ d) >= FACT_COS]
    centre = 0.5 * (parts.samples.min(axis=0) + parts.samples.max(axis=0))
    half = 0.5 * float(np.max(parts.extents))
    for c in parts.candidates:
        if c.kind in ("centroid", "rim", "axis_end", "top_center", "bottom_center", "opening_center"):
            continue  # every object has these: they say nothing about a direction
        d = c.p - centre
        if np.linalg.norm(d) < 0.3 * half:
            continue
        if float(v @ d) / np.linalg.norm(d) >= TOWARDS_COS:
            facts.append(f"towards:{c.name}")
            facts.extend(f"towards:{t}" for t in sorted(c.tags) if f"towards:{t}" not in facts)
        elif float(v @ d) / np.linalg.norm(d) <= -TOWARDS_COS:
            facts.append(f"from:{c.name}")  # pointing from the candidate through the object's centre
    return facts


def direction_candidates(parts: ObjectParts, sampling: str, n_uniform: int) -> list[DirectionCandidate]:
    if sampling == "uniform":
        out = [DirectionCandidate(f"u{i}", v, "uniform") for i, v in enumerate(uniform_directions(n_uniform))]
    else:
        out = [DirectionCandidate(k, np.asarray(AXIS_VECTORS[k], float), "principal_axes") for k in AXIS_IDS]
    # part directions exist in both samplings: they come from the geometry, not from axis sampling
    if parts.front is not None:
        out += [DirectionCandidate("front", parts.front.copy(), "part"),
                DirectionCandidate("back", -parts.front, "part")]
    handle = parts.get("handle")
    if handle is not None and handle.normal is not None and "stick" not in handle.tags and not parts.boxy:
        # a vessel's handle; a box's handle (a drawer's) is grasped from above and pulled straight out
        out.append(DirectionCandidate("handle_approach", handle_approach(handle.normal), "part"))
    if parts.hinge is not None:
        out.append(DirectionCandidate("hinge", parts.hinge.axis.copy(), "part"))
        panel = parts.get("panel_push")
        if panel is not None and panel.normal is not None:
            out.append(DirectionCandidate("outward", panel.normal.copy(), "part"))  # out of the plate's outer face
    for d in out:
        d.facts = direction_facts(d.v, parts, d.key, d.source)
    return out


def direction_facts(v: np.ndarray, parts: ObjectParts, key: str, source: str) -> list[str]:
    """What a candidate direction points along; a part direction (front, hinge) is also a fact of its own."""
    facts = facts_of(v, parts)
    if source == "part" and key not in facts:
        facts.insert(0, key)
    return facts
