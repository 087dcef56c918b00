"""The reasoner interface (four questions) and the caching plumbing every backend shares."""

from __future__ import annotations

import abc
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from pydantic import ValidationError

from omnimanip_cli.reasoning.cache import CacheRecord, ReasonerCache, Usage, image_refs, request_key
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.prompts import RenderedPrompt, render_prompt
from omnimanip_cli.reasoning.types import (
    ANSWER_TYPES,
    CaptionDirectionsAnswer,
    CaptionDirectionsRequest,
    CheckConstraintAnswer,
    CheckConstraintRequest,
    DecomposeAnswer,
    DecomposeRequest,
    GroundPointsAnswer,
    GroundPointsRequest,
    ProposeConstraintsAnswer,
    ProposeConstraintsRequest,
    ReasonerAnswer,
    ReasonerRequest,
)

A = TypeVar("A", bound=ReasonerAnswer)


class Reasoner(abc.ABC):
    """The VLM seat: the four questions OmniManip asks (paper 3.1 to 3.3)."""

    name: ClassVar[str]

    @abc.abstractmethod
    def decompose(self, request: DecomposeRequest) -> DecomposeAnswer:
        """Which marked objects matter, and the ordered stages {action, active, passive}."""

    @abc.abstractmethod
    def ground_points(self, request: GroundPointsRequest) -> GroundPointsAnswer:
        """Interaction points as grid cells (visible: observation; invisible: canonical views)."""

    @abc.abstractmethod
    def caption_directions(self, request: CaptionDirectionsRequest) -> CaptionDirectionsAnswer:
        """Caption each drawn principal axis and score each caption's relevance to the stage."""

    @abc.abstractmethod
    def propose_constraints(self, request: ProposeConstraintsRequest) -> ProposeConstraintsAnswer:
        """Pair the stage's points and directions into an ordered list of constraints (d and theta chosen)."""

    @abc.abstractmethod
    def check_constraint(self, request: CheckConstraintRequest) -> CheckConstraintAnswer:
        """Judge a rendered constraint outcome: success, failure or refine, with a reason."""


def validate_answer(answer_type: type[A], data: Any, request: ReasonerRequest) -> A:
    """Schema validation then the request-dependent checks; raises ValueError with a readable message."""
    try:
        answer = answer_type.model_validate(data)
    except ValidationError as e:
        problems = "; ".join(f"{'.'.join(str(p) for p in err['loc']) or '<root>'}: {err['msg']}"
                             for err in e.errors()[:8])
        raise ValueError(problems) from e
    answer.check_against(request)
    return answer


@dataclass
class BackendReply:
    answer: ReasonerAnswer
    usage: Usage = field(default_factory=Usage)
    calls: int = 1
    latency_s: float = 0.0


@dataclass
class ReasonerStats:
    asked: int = 0
    cache_hits: int = 0
    endpoint_calls: int = 0
    usage: Usage = field(default_factory=Usage)


class CachedReasoner(Reasoner):
    """Answers each question from the cache when it can, else from the backend, then records it."""

    def __init__(self, config: ReasonerConfig, cache_dir: Path | None) -> None:
        self.config = config
        self.cache = ReasonerCache(cache_dir) if cache_dir is not None else None
        self.stats = ReasonerStats()

    @classmethod
    @abc.abstractmethod
    def identity(cls, config: ReasonerConfig) -> tuple[str, dict[str, Any]]:
        """(model, params) that enter the cache key: whatever changes the answer."""

    @abc.abstractmethod
    def _answer(self, request: ReasonerRequest, prompt: RenderedPrompt, key: str) -> BackendReply:
        """Answer a request the cache did not hold."""

    def decompose(self, request: DecomposeRequest) -> DecomposeAnswer:
        return self._ask(request, DecomposeAnswer)

    def ground_points(self, request: GroundPointsRequest) -> GroundPointsAnswer:
        return self._ask(request, GroundPointsAnswer)

    def caption_directions(self, request: CaptionDirectionsRequest) -> CaptionDirectionsAnswer:
        return self._ask(request, CaptionDirectionsAnswer)

    def propose_constraints(self, request: ProposeConstraintsRequest) -> ProposeConstraintsAnswer:
        return self._ask(request, ProposeConstraintsAnswer)

    def check_constraint(self, request: CheckConstraintRequest) -> CheckConstraintAnswer:
        return self._ask(request, CheckConstraintAnswer)

    def request_key(self, request: ReasonerRequest) -> tuple[str, RenderedPrompt]:
        prompt = render_prompt(request)
        model, params = self.identity(self.config)
        hashes = {name: ref.sha256 for name, ref in image_refs(request.images).items()}
        return request_key(prompt, hashes, model, params), prompt

    def _ask(self, request: ReasonerRequest, answer_type: type[A]) -> A:
        assert ANSWER_TYPES[request.question] is answer_type
        self.stats.asked += 1
        key, prompt = self.request_key(request)
        cached = self.cache.get(key) if self.cache is not None else None
        if cached is not None and cached.question == request.question:
            try:
                answer = validate_answer(answer_type, cached.answer, request)
                self.stats.cache_hits += 1
                return answer
            except ValueError:
                pass  # a record that no longer validates is asked again
        started = time.monotonic()
        reply = self._answer(request, prompt, key)
        self.stats.endpoint_calls += reply.calls
        self.stats.usage = self.stats.usage + reply.usage
        if self.cache is not None:
            model, params = self.identity(self.config)
            self.cache.put(CacheRecord(
                key=key, question=request.question, backend=self.name, model=model, params=params,
                prompt_version=prompt.version, prompt_sha256=prompt.sha256, system=prompt.system,
                user=prompt.user, request=request.payload(), images=image_refs(request.images),
                answer=reply.answer.model_dump(mode="json"), usage=reply.usage, calls=reply.calls,
                latency_s=reply.latency_s or (time.monotonic() - started),
            ), request.images)
        assert isinstance(reply.answer, answer_type)
        return reply.answer
