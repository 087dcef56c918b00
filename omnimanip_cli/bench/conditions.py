"""The benchmark's trial matrix: conditions (ablation, viewpoint, sensor noise, displacement) x tasks x seeds.

A condition is what one column of the paper's tables varies. Each maps to config overrides on top of the
user's config (``--config``/``--set``) and to capture settings (camera elevation, depth noise):

- ablation ``none``: the default method; ``open_loop_planning``: RRC off (rrc.enabled=false, the paper's
  Table 1 "open-loop"); ``open_loop_execution``: no tracking, re-targeting or re-planning
  (execute.closed_loop=false); ``uniform_sampling``: candidate directions drawn evenly on the sphere instead of
  the canonical axes (primitives.direction_sampling=uniform, Table 3); ``reasoner_noise=P``: the reasoner's
  answers on primitives corrupted with probability P (reasoner.noise=P; measures what RRC recovers);
- elevation: the third-person camera's, degrees (Table 2's viewpoint sweep);
- depth noise: none, realsense, heavy, for the capture and every observation during the episode;
- perturb: a mid-episode displacement of the last stage's passive object by this many centimetres
  (execute.sim.displace, an evaluation device of the simulator);
- wrist: the wrist camera at the capture, ``look`` (the hand turned to look at the workspace, the default)
  or ``home`` (the arm at home: the wrist camera sees bare table, so the third-person camera alone sees
  the objects).

A trial is keyed by task, seed and the hash of everything that can change its outcome (the resolved config
and the capture settings), so a rerun of the same command skips finished trials.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from omnimanip_cli.artifacts.io import sha256_json
from omnimanip_cli.config import RunConfig, apply_override, build_config

PLAIN_ABLATIONS: dict[str, tuple[str, ...]] = {
    "none": (),
    "open_loop_planning": ("rrc.enabled=false",),
    "open_loop_execution": ("execute.closed_loop=false",),
    "uniform_sampling": ("primitives.direction_sampling=uniform",),
}
NOISE_ABLATION = "reasoner_noise"
ELEVATIONS = (0.0, 25.0, 45.0, 75.0, 90.0)
HASH_CHARS = 12


class ConditionError(ValueError):
    """A condition the benchmark cannot run (unknown ablation, bad number)."""


def ablation_overrides(name: str) -> tuple[str, ...]:
    """The config overrides of one ablation name (``reasoner_noise=P`` with 0 < P <= 1)."""
    if name in PLAIN_ABLATIONS:
        return PLAIN_ABLATIONS[name]
    key, sep, value = name.partition("=")
    if key == NOISE_ABLATION and sep:
        try:
            p = float(value)
        except ValueError:
            raise ConditionError(f"{name!r}: the noise probability {value!r} is not a number") from None
        if not 0.0 < p <= 1.0:
            raise ConditionError(f"{name!r}: the noise probability must lie in (0, 1]")
        return (f"reasoner.noise={p:g}",)
    known = ", ".join([*PLAIN_ABLATIONS, f"{NOISE_ABLATION}=P"])
    raise ConditionError(f"unknown ablation {name!r}; known: {known}")


def canonical_ablation(name: str) -> str:
    """``reasoner_noise=0.30`` -> ``reasoner_noise=0.3`` (one spelling per condition)."""
    ablation_overrides(name)  # refuses what is unknown
    key, sep, value = name.partition("=")
    return f"{key}={float(value):g}" if sep else name


@dataclass(frozen=True)
class Condition:
    ablation: str = "none"
    elevation: float = 45.0
    depth_noise: str = "realsense"
    perturb_cm: float = 0.0
    wrist: str = "look"

    def overrides(self) -> tuple[str, ...]:
        out = ablation_overrides(self.ablation)
        if self.perturb_cm > 0:
            out += ("execute.sim.displace.enabled=true", f"execute.sim.displace.distance={self.perturb_cm / 100:g}")
        return out

    def label(self) -> str:
        parts = [self.ablation, f"elev {self.elevation:g}", f"noise {self.depth_noise}"]
        if self.perturb_cm > 0:
            parts.append(f"perturb {self.perturb_cm:g} cm")
        if self.wrist != "look":
            parts.append(f"wrist {self.wrist}")
        return ", ".join(parts)


@dataclass(frozen=True)
class TrialSpec:
    """One trial as a worker needs it (picklable: the config travels as its JSON)."""

    task: str
    seed: int
    condition: Condition
    config: dict[str, Any]
    config_hash: str
    base_hash: str  # the user's config before the condition's overrides (tells --set variants apart)
    image_size: tuple[int, int]
    run_dir: str
    keep: str = "failed"
    extra: dict[str, Any] = field(default_factory=dict)  # what a stub trial function may need in tests

    @property
    def key(self) -> str:
        return trial_key(self.task, self.seed, self.config_hash)

    def run_config(self) -> RunConfig:
        return RunConfig.model_validate(self.config)

    def describe(self) -> dict[str, Any]:
        return {"task": self.task, "seed": self.seed, **asdict(self.condition), "image_size": list(self.image_size),
                "config_hash": self.config_hash, "base_hash": self.base_hash}


def trial_key(task: str, seed: int, config_hash: str) -> str:
    return f"{task}/{seed}/{config_hash}"


def condition_config(base: RunConfig, condition: Condition) -> RunConfig:
    data = base.model_dump(mode="json")
    for o in condition.overrides():
        apply_override(data, o)
    return build_config(data)


def config_hash(config: RunConfig, condition: Condition, image_size: tuple[int, int]) -> str:
    capture = {"elevation": condition.elevation, "depth_noise": condition.depth_noise, "image_size": list(image_size),
               "wrist": condition.wrist}
    return sha256_json({"config": config.model_dump(mode="json"), "capture": capture})[:HASH_CHARS]


def conditions(ablations: list[str], elevations: list[float], depth_noises: list[str],
               perturbs_cm: list[float], wrists: tuple[str, ...] | list[str] = ("look",)) -> list[Condition]:
    """Every combination, ablations outermost (a table's columns), duplicates removed."""
    out: list[Condition] = []
    for a in ablations:
        for e in elevations:
            for n in depth_noises:
                for p in perturbs_cm:
                    for w in wrists:
                        c = Condition(canonical_ablation(a), float(e), n, float(p), w)
                        if c not in out:
                            out.append(c)
    return out


def trial_matrix(base: RunConfig, conds: list[Condition], tasks: list[str], seeds: list[int],
                 image_size: tuple[int, int], out_dir: str, keep: str = "failed") -> list[TrialSpec]:
    """Condition by condition, task by task, seed by seed: a partial run covers whole conditions first."""
    base_hash = sha256_json(base.model_dump(mode="json"))[:HASH_CHARS]
    specs: list[TrialSpec] = []
    for c in conds:
        cfg = condition_config(base, c)
        h = config_hash(cfg, c, image_size)
        data = cfg.model_dump(mode="json")
        for task in tasks:
            for seed in seeds:
                specs.append(TrialSpec(task, seed, c, data, h, base_hash, tuple(image_size),
                                       f"{out_dir}/{task}/seed_{seed}-{h[:8]}", keep))
    return specs


def parse_floats(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConditionError(f"{what}: {text!r} is not a comma-separated list of numbers") from None
    if not values:
        raise ConditionError(f"{what}: no value given")
    return values
