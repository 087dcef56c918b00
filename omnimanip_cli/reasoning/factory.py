"""``make_reasoner``: the configured backend, with its cache under the stage's ``RUN/reasoner/``."""

from __future__ import annotations

from pathlib import Path

from omnimanip_cli.backends import get_backend

# Built-in backends register on import.
from omnimanip_cli.reasoning.backends import openai_chat as _openai_chat  # noqa: F401
from omnimanip_cli.reasoning.backends import replay as _replay  # noqa: F401
from omnimanip_cli.reasoning.base import Reasoner
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.rules import backend as _rules  # noqa: F401


def make_reasoner(config: ReasonerConfig, cache_dir: Path | None) -> Reasoner:
    """A reasoner of ``config.backend``; ``cache_dir`` None disables the cache (``check`` uses that). With
    ``config.noise`` > 0 it is wrapped in the noise device (answers corrupted after the cache)."""
    reasoner = get_backend("reasoner", config.backend)(config, cache_dir)
    if config.noise > 0:
        from omnimanip_cli.reasoning.noise import NoisyReasoner

        return NoisyReasoner(reasoner, config.noise, config.noise_seed)
    return reasoner
