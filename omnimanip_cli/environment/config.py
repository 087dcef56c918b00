"""Typed configuration of the execute stage (the environment it runs in, closed-loop execution)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ExecuteConfig(_Section):
    backend: str = Field("sim", description="sim (rebuild RUN/sim/scene.json in MuJoCo) | python (an Environment "
                         "handed in through omnimanip_cli.execute(run_dir, env))")
    closed_loop: bool = Field(True, description="track object poses and re-solve; false: follow the first plan")
    max_replans: int = Field(2, ge=0, description="re-perceive and re-plan a failed stage at most this often")
