"""Typed configuration of the solve stage (grasps, pose optimisation, trajectory)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class SolveConfig(_Section):
    backend: str = Field("antipodal", description="grasp source: antipodal (sampled on the perceived mesh) | "
                         "oracle (the simulator's part frames; reads RUN/sim/)")
    optimizer: Literal["torch", "slsqp", "dual_annealing"] = Field(
        "torch", description="end-effector pose optimiser; slsqp and dual_annealing are the ReKep-style baseline")
    collision_margin: float = Field(0.01, ge=0, description="d_min of L_collision, m")
