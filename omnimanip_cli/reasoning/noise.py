"""``reasoner.noise: P``, an evaluation device that measures what RRC recovers (paper 3.3): wraps any reasoner
and, with probability P per answer, corrupts what it says about primitives: reorders the ranked points (or
moves the best point to another candidate) or shuffles the directions' scores. Seeded per request, so a
rerun corrupts the same answers the same way. It never runs unless configured (P = 0 by default)."""

from __future__ import annotations

import hashlib
import json

import numpy as np

from omnimanip_cli.reasoning.base import Reasoner
from omnimanip_cli.reasoning.types import (
    AxisCaption,
    CaptionDirectionsAnswer,
    CaptionDirectionsRequest,
    CheckConstraintAnswer,
    CheckConstraintRequest,
    DecomposeAnswer,
    DecomposeRequest,
    GroundedPoint,
    GroundPointsAnswer,
    GroundPointsRequest,
    ProposeConstraintsAnswer,
    ProposeConstraintsRequest,
    ReasonerRequest,
)


class NoisyReasoner(Reasoner):
    name = "noisy"

    def __init__(self, inner: Reasoner, probability: float, seed: int = 0) -> None:
        if not 0.0 <= probability <= 1.0:
            raise ValueError(f"reasoner.noise must lie in 0..1, got {probability}")
        self.inner, self.probability, self.seed = inner, probability, seed
        self.corrupted = 0

    def _rng(self, request: ReasonerRequest) -> np.random.Generator:
        digest = hashlib.sha256(json.dumps(request.payload(), sort_keys=True).encode()).hexdigest()
        return np.random.default_rng([self.seed, int(digest[:12], 16)])

    def decompose(self, request: DecomposeRequest) -> DecomposeAnswer:
        return self.inner.decompose(request)

    def ground_points(self, request: GroundPointsRequest) -> GroundPointsAnswer:
        answer = self.inner.ground_points(request)
        rng = self._rng(request)
        if rng.random() >= self.probability or not answer.points:
            return answer
        self.corrupted += 1
        points = list(answer.points)
        others = [c for c in request.candidates if c.id not in {p.candidate for p in points} and c.cells]
        if len(points) > 1 and (not others or rng.random() < 0.5):
            j = int(rng.integers(1, len(points)))
            points[0], points[j] = points[j], points[0]
        elif others:
            c = others[int(rng.integers(len(others)))]
            view = next(iter(c.cells))
            points[0] = GroundedPoint(name=c.name, view=view, cell=c.cells[view], visible=c.visible, candidate=c.id)
        return GroundPointsAnswer(reasoning=f"{answer.reasoning} [noise]", points=points)

    def caption_directions(self, request: CaptionDirectionsRequest) -> CaptionDirectionsAnswer:
        answer = self.inner.caption_directions(request)
        rng = self._rng(request)
        if rng.random() >= self.probability:
            return answer
        self.corrupted += 1
        scores = [d.score for d in answer.directions]
        order = rng.permutation(len(scores))
        return CaptionDirectionsAnswer(directions=[AxisCaption(axis_id=d.axis_id, caption=d.caption,
                                                               score=scores[int(k)])
                                                   for d, k in zip(answer.directions, order, strict=True)])

    def propose_constraints(self, request: ProposeConstraintsRequest) -> ProposeConstraintsAnswer:
        return self.inner.propose_constraints(request)

    def check_constraint(self, request: CheckConstraintRequest) -> CheckConstraintAnswer:
        return self.inner.check_constraint(request)
