"""The run configuration: one YAML file, typed, every key defaulted, ``--set section.key=value`` overrides.

Each stage's params hash is computed from the sections that stage declares (its own, plus
``reasoner`` for the stages that ask it), so editing one stage's setting leaves earlier stages up to date.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from omnimanip_cli.environment.config import ExecuteConfig
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.perception.config import CanonicalizeConfig, MeshConfig, SegmentConfig
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.reasoning.config import ReasonerConfig


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PrimitivesConfig(_Section):
    backend: str = Field("reasoner", description="reasoner: ask the configured reasoner (reasoner.backend)")
    grid_size: int = Field(8, ge=2, description="cells per side of the labelled Cartesian grid")
    direction_sampling: Literal["principal_axes", "uniform"] = Field(
        "principal_axes", description="candidate directions: the six signed canonical axes, or N drawn evenly on "
        "the sphere (the paper's Table 3 ablation)")
    uniform_directions: int = Field(14, ge=2, description="N of uniform sampling")


class GeometricCheckerConfig(_Section):
    penetration_mm: float = Field(4.0, gt=0, description="deeper than this into the table or a perceived mesh "
                                  "is a collision")
    reach: Literal["panda", "sphere", "none"] = Field("panda", description="reachability of the implied TCP: IK on "
                                                      "the project's Panda at the world origin, a reach sphere "
                                                      "(another robot), or none")
    reach_radius: float = Field(0.85, gt=0, description="m, the reach sphere's radius about the world origin")


class RRCConfig(_Section):
    backend: str = Field("geometric", description="the checker: geometric (embedded) | vlm (the geometric checks, "
                         "then the reasoner's check_constraint on the renders)")
    geometric: GeometricCheckerConfig = GeometricCheckerConfig()
    render: bool = Field(True, description="render every checked outcome to RUN/rrc/renders/")
    enabled: bool = Field(True, description="false: take the top candidate unchecked (open-loop planning)")
    max_initial: int = Field(6, ge=1, description="maxSteps N: candidates checked in the initial phase")
    max_refine: int = Field(6, ge=1, description="maxSteps M: resampled candidates checked after a refine")
    refine_samples: int = Field(6, ge=1, description="directions resampled in a cone on 'refine'")
    cone_deg: float = Field(20.0, gt=0, le=90, description="half-angle of the resampling cone")
    seed: int = Field(0, description="seed of the resampling")
    resample_primitives: bool = Field(True, description="our extension of Algorithm 1: once K_i is exhausted, "
                                      "retry its top candidate with one primitive swapped: another point of the "
                                      "kind the action needs, another direction of the object")
    max_alternatives: int = Field(8, ge=1, description="checks allowed in that alternatives phase")


class VizConfig(_Section):
    enabled: bool = Field(True, description="log every stage to RUN/recording.rrd")


class RunConfig(_Section):
    segment: SegmentConfig = SegmentConfig()
    mesh: MeshConfig = MeshConfig()
    canonicalize: CanonicalizeConfig = CanonicalizeConfig()
    primitives: PrimitivesConfig = PrimitivesConfig()
    rrc: RRCConfig = RRCConfig()
    solve: SolveConfig = SolveConfig()
    execute: ExecuteConfig = ExecuteConfig()
    reasoner: ReasonerConfig = ReasonerConfig()
    viz: VizConfig = VizConfig()

    def section(self, name: str) -> dict[str, Any]:
        return getattr(self, name).model_dump(mode="json")


def _parse_value(text: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def apply_override(data: dict[str, Any], assignment: str) -> None:
    """Apply one ``a.b.c=value`` override in place (value parsed as YAML)."""
    if "=" not in assignment:
        raise BadInputError(None, f"override {assignment!r} must look like section.key=value", field="--set")
    key, value = assignment.split("=", 1)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise BadInputError(None, f"override {assignment!r} has an empty key", field="--set")
    node = data
    for p in parts[:-1]:
        child = node.setdefault(p, {})
        if not isinstance(child, dict):
            raise BadInputError(None, f"{'.'.join(parts)}: {p} is not a section", field="--set")
        node = child
    node[parts[-1]] = _parse_value(value)


def build_config(data: dict[str, Any], source: Path | None = None) -> RunConfig:
    try:
        return RunConfig.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        field = ".".join(str(p) for p in err["loc"])
        raise BadInputError(source, err["msg"], field=field) from e


def load_config_data(path: Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "config file not found")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise BadInputError(path, f"not valid YAML ({e})") from e
    if not isinstance(data, dict):
        raise BadInputError(path, "a config file must be a mapping of sections")
    return data


def resolve_config(base: Path | None, overrides: list[str] | None = None) -> RunConfig:
    data = load_config_data(base) if base is not None else {}
    for o in overrides or []:
        apply_override(data, o)
    return build_config(data, base)


def dump_config(config: RunConfig) -> str:
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False)
