"""``bench solve``: the end-effector pose optimisers on the constraint sets of real runs.

For every run (rrc done), the planner plans the task with the embedded defaults and hands over each pose
problem it meets (the object stages and the gripper's contact poses). Each problem is then solved by every
optimiser:
- cold: from scratch (torch: the multi-start LM of planning/targets.py; slsqp and dual_annealing: from the
  first cold start, as ReKep solves a subgoal from scratch);
- warm: after the passive object moved 1 cm sideways and turned 3 degrees about its up axis (a tracked pose
  update), from that optimiser's cold solution (torch: one LM start; both scipy baselines: SLSQP alone, as
  ReKep re-solves from its previous solution without the global search).
Recorded: wall time per solve, whether the constraint and the collision tolerance were met, the distance
and angle errors. The collision back-ends are timed on the same points (SDF grid vs open3d's
RaycastingScene), and each run's segment..solve stage durations are read from its manifest.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

import numpy as np
import open3d as o3d
import torch

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.geometry.transforms import apply, rotate_about_line
from omnimanip_cli.planning.baselines import optimize_scipy
from omnimanip_cli.planning.losses import Obstacle, PoseProblem, TorchLoss
from omnimanip_cli.planning.optimize import PoseSolution, optimize_lm
from omnimanip_cli.planning.plan import PlanFailed, Planner, StageTask
from omnimanip_cli.planning.sdf import raycasting_scene
from omnimanip_cli.planning.targets import cold_starts
from omnimanip_cli.stages.solve import read_heat, read_scene, read_stages

OPTIMIZERS = ("torch", "slsqp", "dual_annealing")
PIPELINE = ("segment", "mesh", "canonicalize", "primitives", "rrc", "solve")


@dataclasses.dataclass
class Record:
    run: str
    stage: int
    action: str
    optimizer: str
    mode: str  # cold | warm
    ms: float
    met: bool
    distance_cm: float | None
    angle_deg: float | None
    depth_mm: float
    iterations: int


def moved(problem: PoseProblem, shift: tuple[float, float, float] = (0.01, 0.0, 0.0), turn_deg: float = 3.0,
          ) -> PoseProblem:
    """The problem after its passive object moved by ``shift`` (world) and turned about its up axis."""
    Tp = np.asarray(problem.T_world_passive, float)
    T_new = rotate_about_line(Tp, Tp[:3, 3], Tp[:3, 2], np.radians(turn_deg))
    T_new[:3, 3] += np.asarray(shift)
    delta = T_new @ np.linalg.inv(Tp)
    passive = problem.constraint.passive.object
    obstacles = []
    for ob in problem.obstacles:
        if ob.body.name == passive:
            body = dataclasses.replace(ob.body, T_world_canon=delta @ ob.body.T_world_canon)
            obstacles.append(Obstacle(body, ob.held_margin, ob.hand_margin))
        else:
            obstacles.append(ob)
    return dataclasses.replace(problem, T_world_passive=T_new, obstacles=obstacles)


def _solve(problem: PoseProblem, optimizer: str, config: RunConfig, start: np.ndarray | None,
           ) -> tuple[PoseSolution, float]:
    cfg = config.solve
    loss = TorchLoss(problem)
    t0 = time.perf_counter()
    if optimizer == "torch":
        if start is None:
            sols, _ = optimize_lm(loss, cold_starts(problem, cfg.optimize.cold_starts), cfg.optimize.cold_iterations,
                                  cfg.optimize.stop_gain)
        else:
            sols, _ = optimize_lm(loss, [start], cfg.optimize.warm_iterations, cfg.optimize.stop_gain)
    else:
        method = optimizer if start is None else "slsqp"
        sols = optimize_scipy(loss, start if start is not None else cold_starts(problem, 1)[0], method,
                              cfg.baseline, cfg.trajectory)
    return sols[0], (time.perf_counter() - t0) * 1000.0


def collect_problems(run: RunDir, config: RunConfig) -> tuple[list[tuple[StageTask, PoseProblem]], str]:
    """The pose problems the planner meets on ``run`` (and how planning ended)."""
    scene = read_scene(run, config.solve.sdf)
    stages = read_stages(run)
    problems: list[tuple[StageTask, PoseProblem]] = []
    planner = Planner(scene, config.solve, read_heat(run, stages),
                      on_problem=lambda stage, problem, warm: problems.append((stage, problem)))
    try:
        planner.plan(stages)
        outcome = "planned"
    except PlanFailed as e:
        outcome = f"failed at stage {e.stage_index}: {e.reason}"
    return problems, outcome


def collision_timing(problem: PoseProblem, repeats: int = 20) -> dict[str, float]:
    """ms per query of the problem's collision points against its obstacles: SDF grids vs RaycastingScene."""
    T = np.asarray(problem.T_current, float)
    pts = apply(T, np.concatenate([apply(problem.T_tcp_active, problem.held_points), problem.hand_points])
                if len(problem.held_points) else problem.hand_points)
    pts = np.repeat(pts[None], 12, 0).reshape(-1, 3)  # a cold solve's batch of 12 starts
    tp = torch.as_tensor(pts)
    scenes = [raycasting_scene(apply(o.body.T_world_canon, o.body.vertices), o.body.faces) for o in problem.obstacles]
    t0 = time.perf_counter()
    for _ in range(repeats):
        for o in problem.obstacles:
            Tw = o.body.T_world_canon
            o.body.sdf.query_torch((tp - torch.as_tensor(Tw[:3, 3])) @ torch.as_tensor(Tw[:3, :3]), gradient=True)
    grid = (time.perf_counter() - t0) / repeats * 1000
    q = o3d.core.Tensor(pts.astype(np.float32))
    t0 = time.perf_counter()
    for _ in range(repeats):
        for sc in scenes:
            sc.compute_signed_distance(q)
    ray = (time.perf_counter() - t0) / repeats * 1000
    return {"points": float(len(pts)), "obstacles": float(len(scenes)), "sdf_grid_ms": grid, "raycasting_ms": ray}


def pipeline_seconds(run: RunDir) -> float | None:
    """segment..solve stage durations summed from the manifest (None unless all six are done)."""
    stages = run.read_manifest().stages
    if not all(s in stages and stages[s].status == "done" and stages[s].duration_s is not None for s in PIPELINE):
        return None
    return float(sum(stages[s].duration_s for s in PIPELINE))  # type: ignore[misc]


def bench_solve(runs: list[Path], config: RunConfig, optimizers: tuple[str, ...] = OPTIMIZERS, repeats: int = 3,
                progress=lambda msg: None) -> dict[str, Any]:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    records: list[Record] = []
    runs_out, collision = [], []
    try:
        for path in runs:
            run = RunDir(path)
            rrc = run.read_manifest().stages.get("rrc")
            if rrc is None or rrc.status != "done":
                why = "rrc has not run" if rrc is None else f"rrc {rrc.status}: {(rrc.error or '')[:120]}"
                runs_out.append({"run": str(path), "skipped": why})
                progress(f"{path.name}: skipped ({why})")
                continue
            problems, outcome = collect_problems(run, config)
            runs_out.append({"run": str(path), "problems": len(problems), "planning": outcome,
                             "segment_to_solve_s": pipeline_seconds(run)})
            progress(f"{path.name}: {len(problems)} pose problems ({outcome[:80]})")
            for k, (stage, problem) in enumerate(problems):
                if k == 0:
                    collision.append(collision_timing(problem))
                for opt in optimizers:
                    n = repeats if opt != "dual_annealing" else 1
                    cold = warm = None
                    for _ in range(n):
                        cold, ms = _solve(problem, opt, config, None)
                        records.append(_record(path, stage, opt, "cold", cold, ms))
                    assert cold is not None
                    shifted = moved(problem)
                    for _ in range(n):
                        warm, ms = _solve(shifted, opt, config, cold.T_world_tcp)
                        records.append(_record(path, stage, opt, "warm", warm, ms))
                    progress(f"  stage {stage.index} {stage.action} {opt}: cold {records[-n - 1].ms:.0f} ms "
                             f"met={cold.met}, warm {records[-1].ms:.1f} ms met={warm.met if warm else None}")
    finally:
        torch.set_num_threads(threads)
    return {"runs": runs_out, "summary": summarize(records, optimizers), "collision": _collision_summary(collision),
            "segment_to_solve_s": _stats([r["segment_to_solve_s"] for r in runs_out
                                          if r.get("segment_to_solve_s") is not None]),
            "records": [dataclasses.asdict(r) for r in records]}


def _record(path: Path, stage: StageTask, opt: str, mode: str, s: PoseSolution, ms: float) -> Record:
    return Record(path.name, stage.index, stage.action, opt, mode, round(ms, 3), s.met,
                  None if s.distance_m is None else round(100 * s.distance_m, 3),
                  None if s.angle_deg is None else round(s.angle_deg, 3), round(1000 * s.depth, 3), s.iterations)


def _stats(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    a = np.asarray(values, float)
    return {"n": float(len(a)), "median": float(np.median(a)), "p95": float(np.percentile(a, 95)),
            "max": float(a.max())}


def summarize(records: list[Record], optimizers: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for opt in optimizers:
        row: dict[str, Any] = {}
        for mode in ("cold", "warm"):
            rs = [r for r in records if r.optimizer == opt and r.mode == mode]
            row[mode] = {"ms": _stats([r.ms for r in rs]), "met": float(np.mean([r.met for r in rs])) if rs else None,
                         "distance_cm": _stats([r.distance_cm for r in rs if r.distance_cm is not None]),
                         "angle_deg": _stats([r.angle_deg for r in rs if r.angle_deg is not None]),
                         "depth_mm": _stats([r.depth_mm for r in rs])}
        out[opt] = row
    return out


def _collision_summary(rows: list[dict[str, float]]) -> dict[str, Any] | None:
    if not rows:
        return None
    return {"queries": len(rows), "points_median": float(np.median([r["points"] for r in rows])),
            "sdf_grid_ms": _stats([r["sdf_grid_ms"] for r in rows]),
            "raycasting_ms": _stats([r["raycasting_ms"] for r in rows])}


def table(result: dict[str, Any]) -> str:
    """The summary as a markdown table."""
    lines = ["| optimizer | cold median ms | cold p95 ms | warm median ms | warm p95 ms | met cold | met warm | "
             "distance err cm (median cold) | angle err deg (median cold) |",
             "|---|---|---|---|---|---|---|---|---|"]

    def f(x: dict[str, float] | None, key: str, fmt: str = "{:.1f}") -> str:
        return "-" if x is None else fmt.format(x[key])

    for opt, row in result["summary"].items():
        c, w = row["cold"], row["warm"]
        met_c = "-" if c["met"] is None else f"{100 * c['met']:.0f}%"
        met_w = "-" if w["met"] is None else f"{100 * w['met']:.0f}%"
        lines.append(f"| {opt} | {f(c['ms'], 'median')} | {f(c['ms'], 'p95')} | {f(w['ms'], 'median')} | "
                     f"{f(w['ms'], 'p95')} | {met_c} | {met_w} | {f(c['distance_cm'], 'median', '{:.2f}')} | "
                     f"{f(c['angle_deg'], 'median', '{:.2f}')} |")
    return "\n".join(lines)

