"""Algorithm 1 of the paper, as it states it.

k runs over K_i up to maxSteps N; the checker answers success, failure or refine. On the first refine, the
candidate's direction v is resampled: six directions uniformly inside a cone around it replace K_i, maxSteps
becomes M and the refine flag is set (a second refine counts as a failure). Success returns the constraint;
exhausting the list fails the stage.

One extension of ours (rrc/alternatives.py): the paper resamples a direction in a cone only, so a wrong
interaction point, or a direction far from the right one, that every candidate of K_i shares is never
recovered. When the list is exhausted and ``alternatives`` is given, the top candidate is tried once more with
one primitive swapped at a time (the "alternatives" phase, up to ``max_alternatives`` checks, candidates
already checked skipped, a refine still allowed there if none happened before).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.geometry.transforms import perpendicular

Verdict = Literal["success", "failure", "refine"]
Phase = Literal["initial", "refine", "alternatives"]


@dataclass
class Check:
    verdict: Verdict
    reason: str
    measured: dict[str, float] = field(default_factory=dict)
    renders: list[str] = field(default_factory=list)
    outcome: np.ndarray | None = None  # the pose the checked candidate leads to


@dataclass
class Iteration:
    k: int
    phase: Phase
    candidate: Constraint
    check: Check
    seconds: float


@dataclass
class RRCResult:
    iterations: list[Iteration]
    accepted: Constraint | None
    outcome: np.ndarray | None
    reason: str


Checker = Callable[[Constraint, bool, int, str], Check]  # (candidate, refining, k, phase) -> Check
Alternatives = Callable[[Constraint], list[Constraint]]  # the candidate with one primitive swapped, best first


def cone_directions(v: np.ndarray, half_angle_deg: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` unit vectors drawn uniformly (by solid angle) inside the cone of ``half_angle_deg`` around ``v``."""
    v = np.asarray(v, float) / np.linalg.norm(v)
    cos_max = np.cos(np.radians(half_angle_deg))
    cos_t = rng.uniform(cos_max, 1.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    e1 = perpendicular(v)
    e2 = np.cross(v, e1)
    sin_t = np.sqrt(1.0 - cos_t**2)
    out = cos_t[:, None] * v + sin_t[:, None] * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def resample(c: Constraint, half_angle_deg: float, n: int, rng: np.random.Generator) -> list[Constraint]:
    """``n`` copies of ``c`` whose interaction direction is resampled in the cone around it: the active
    direction of a held object, the passive (approach) direction of a gripper constraint."""
    gripper = c.active.object is None
    v = np.asarray(c.passive.v if gripper else c.active.v, float)
    out = []
    for j, d in enumerate(cone_directions(v, half_angle_deg, n, rng)):
        d = np.round(d, 6)
        d = (d / np.linalg.norm(d)).tolist()
        if gripper:
            new = c.model_copy(update={"passive": c.passive.model_copy(update={"v": d, "direction": None})})
        else:
            new = c.model_copy(update={"active": c.active.model_copy(update={"v": d, "direction": None})})
        out.append(new.model_copy(update={"id": f"{c.id}-r{j}", "provenance": f"rrc resample of {c.id} in a "
                                          f"{half_angle_deg:g} deg cone"}))
    return out


def _signature(c: Constraint) -> tuple:
    """What a check depends on: the points, the directions and the terms (not the id or provenance)."""
    return (c.kind, c.active.point, tuple(np.round(c.active.v, 3)), c.passive.point, tuple(np.round(c.passive.v, 3)),
            None if c.distance is None else (c.distance.target, c.distance.along),
            None if c.angle is None else c.angle.target_deg)


def run_rrc(candidates: list[Constraint], checker: Checker, *, max_initial: int, max_refine: int,
            refine_samples: int = 6, cone_deg: float = 20.0, rng: np.random.Generator | None = None,
            alternatives: Alternatives | None = None, max_alternatives: int = 8) -> RRCResult:
    rng = rng if rng is not None else np.random.default_rng(0)
    queue = list(candidates)
    k, max_steps, refining = 0, max_initial, False
    phase: Phase = "initial"
    alternatives_tried = alternatives is None or not candidates
    iterations: list[Iteration] = []
    last_reason = "no candidate constraint"
    while True:
        if not (k < max_steps and k < len(queue)):
            if alternatives_tried:
                break
            alternatives_tried = True
            assert alternatives is not None
            checked = {_signature(it.candidate) for it in iterations}
            queue = [a for a in alternatives(candidates[0]) if _signature(a) not in checked][:max_alternatives]
            k, max_steps, phase = 0, max_alternatives, "alternatives"
            continue
        c = queue[k]
        k += 1
        t0 = time.perf_counter()
        check = checker(c, refining, len(iterations) + 1, phase)
        if refining and check.verdict == "refine":  # only one refinement phase
            check = Check("failure", f"{check.reason} (already refining)", check.measured, check.renders,
                          check.outcome)
        iterations.append(Iteration(len(iterations) + 1, phase, c, check, time.perf_counter() - t0))
        last_reason = check.reason
        if check.verdict == "refine":
            queue = resample(c, cone_deg, refine_samples, rng)
            k, max_steps, refining, phase = 0, max_refine, True, "refine"
        elif check.verdict == "success":
            return RRCResult(iterations, c, check.outcome, check.reason)
    return RRCResult(iterations, None, None, last_reason)
