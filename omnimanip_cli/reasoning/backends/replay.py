"""Backend ``replay``: answers from a folder of recorded cache records; a miss names the request hash.

Keys are computed as the recording backend (``reasoner.replay_of``) computes them, so a copied
``RUN/reasoner/`` folder replays a run exactly.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.reasoning.base import BackendReply, CachedReasoner, validate_answer
from omnimanip_cli.reasoning.cache import ReasonerCache
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.errors import MalformedAnswer, ReasonerError, ReplayMiss
from omnimanip_cli.reasoning.prompts import RenderedPrompt
from omnimanip_cli.reasoning.types import ANSWER_TYPES, ReasonerRequest


@register("reasoner", "replay")
class ReplayReasoner(CachedReasoner):
    name = "replay"

    def __init__(self, config: ReasonerConfig, cache_dir: Path | None) -> None:
        super().__init__(config, cache_dir)
        if not config.replay_dir:
            raise ReasonerError("reasoner.backend replay needs reasoner.replay_dir (a folder of records)")
        if not Path(config.replay_dir).is_dir():
            raise ReasonerError(f"reasoner.replay_dir {config.replay_dir} is not a folder")
        self.source = ReasonerCache(Path(config.replay_dir))

    @classmethod
    def identity(cls, config: ReasonerConfig) -> tuple[str, dict[str, Any]]:
        recorder = get_backend("reasoner", config.replay_of)
        if recorder is cls:
            raise ReasonerError("reasoner.replay_of must name the backend that recorded, not replay")
        return recorder.identity(config)

    def _answer(self, request: ReasonerRequest, prompt: RenderedPrompt, key: str) -> BackendReply:
        record = self.source.get(key)
        if record is None or record.question != request.question:
            raise ReplayMiss(key, request.question, str(self.config.replay_dir))
        try:
            answer = validate_answer(ANSWER_TYPES[request.question], record.answer, request)
        except ValueError as e:
            raise MalformedAnswer(f"replay record {key} does not validate: {e}") from e
        return BackendReply(answer, record.usage, calls=0, latency_s=0.0)
