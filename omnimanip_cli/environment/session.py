"""What an execute backend hands the stage: an environment, and what else it can offer around it.

A real robot offers only the environment (nobody judges success, no ground truth). The simulator
also offers the task predicate (``judge``), true object poses for the tracking error (``truth``),
evaluation devices that want to know when a stage starts (``listeners``) and a capture writer that
adds its ground truth beside a fresh observation (``capture``, so that a re-plan can use oracle
backends too).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from omnimanip_cli.environment.protocol import Environment, Observation


@dataclass
class EnvironmentSession:
    env: Environment
    judged_by: Literal["simulator", "environment", "none"] = "none"
    judge: Callable[[], bool] | None = None
    truth: Callable[[], dict[str, np.ndarray]] | None = None  # perceived label -> true T_world_object
    listeners: list[Callable[[int], None]] = field(default_factory=list)
    capture: Callable[[Path, Observation], None] | None = None  # writes RUN/observation (+ extras) of obs
    diagnostics: Callable[[], dict[str, object]] | None = None  # numbers behind the judge's verdict
    events: Callable[[], list[tuple[float, str]]] | None = None  # what the environment did on its own (devices)
    owns_env: bool = True  # close the environment when the episode ends

    def close(self) -> None:
        if self.owns_env:
            self.env.close()


def python_session(env: Environment) -> EnvironmentSession:
    """An environment handed in by the caller: it judges success only if it has a ``success()`` method."""
    judge = getattr(env, "success", None)
    if callable(judge):
        return EnvironmentSession(env=env, judged_by="environment", judge=lambda: bool(judge()), owns_env=False)
    return EnvironmentSession(env=env, owns_env=False)
