"""``omnimanip eval primitives``: capture simulated scenes, run segment .. primitives (and rrc), score the
constraints each stage chose against the simulator's named parts and joint axes.

One record per stage of the task's expected plan (sim/tasks/*.py ``expected_stages``); the answer key is
evaluation/primitives_truth.py. The constraint scored is the top-ranked one of K_i (primitives/constraints.json),
or with ``rrc`` the one RRC accepted (rrc/rrc.json). Per stage:
- ``active_err_cm`` / ``passive_err_cm``: distance of the chosen interaction point (the primitive's canonical
  point through the perceived pose of canonicalize) to the nearest ground-truth part it should be;
- ``direction_right``: every direction the key names is within ``DIRECTION_TOL_DEG`` of the true one
  (``APPROACH_TOL_DEG`` for a grasp's approach, which solve refines; modulo sign where only the line counts);
  for articulated stages also the motion: its direction (axis times the sense of its travel) within
  ``DIRECTION_TOL_DEG`` of the true motion;
- ``axis_err_deg`` (motion axis against the joint axis, as lines), ``sense_right``, ``axis_offset_cm`` (a
  true point on a hinge or turn axis to the predicted axis line);
- ``plan_correct``: every point within ``POINT_TOL_CM`` and ``direction_right``;
- ``direction_rank`` / ``correct_rank``: the 1-based rank in K_i of the first candidate whose directions are
  right / that is plan-correct (None: no candidate is);
- with rrc: ``rrc_iterations``, ``rrc_s`` (the stage's iterations' seconds), which candidate was accepted.
Failures are records too, never dropped: a stage that did not run, a plan whose stage acts on other objects
than expected (``failure`` says which), a missing point or motion. Their metrics are None and the summaries
count them beside the medians; rates count them as not right.

Objects are matched to ground truth as perception_eval does (Hungarian assignment on mask IoU).
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from omnimanip_cli.artifacts.models import (
    Constraint,
    ConstraintsArtifact,
    PosesArtifact,
    Primitive,
    RRCArtifact,
    TaskPlanArtifact,
)
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.evaluation.metrics import angle_deg, median, p90
from omnimanip_cli.evaluation.perception_eval import PERCEPTION_STAGES, expected_stages, match_instances
from omnimanip_cli.evaluation.primitives_truth import (
    TRUTH,
    Approach,
    DirectionTarget,
    StageTruth,
    axis_vector,
    expected_direction,
    part_position,
    point_error_m,
)
from omnimanip_cli.evaluation.seeds import seed_set
from omnimanip_cli.perception.oracle import read_ground_truth

POINT_TOL_CM = 3.0
DIRECTION_TOL_DEG = 15.0
APPROACH_TOL_DEG = 60.0
AXIS_TARGET_DEG = 10.0
CAPTURE_KEY = "eval_capture.json"


# ------------------------------------------------------------------ running


def _stage_ok(run: RunDir, name: str) -> bool:
    rec = run.read_manifest().stages.get(name)
    return rec is not None and rec.status == "done"


def run_stages(run_root: Path, config: RunConfig, with_rrc: bool) -> tuple[dict[str, float], str | None]:
    """segment .. primitives (.. rrc) through the stage runner, skipping stages already up to date (a kept
    work folder); ({stage: seconds as the manifest recorded them}, first error or None)."""
    from omnimanip_cli.runner import check_stage, execute_stage
    from omnimanip_cli.stages.registry import get_stage

    run = RunDir(run_root)
    seconds: dict[str, float] = {}
    for name in (*PERCEPTION_STAGES, "primitives", *(("rrc",) if with_rrc else ())):
        stage = get_stage(name)
        if check_stage(run, stage, config, run.read_manifest()).stale:
            result = execute_stage(run, stage, config)
            if result.outcome == "failed":
                seconds[name] = round(result.duration_s, 3)
                return seconds, f"{name}: {(result.error or 'failed').splitlines()[0]}"
        seconds[name] = float(run.read_manifest().stages[name].duration_s or 0.0)
    return seconds, None


def ensure_capture(task: str, seed: int, run_root: Path, *, elevation: float, image_size: tuple[int, int],
                   depth_noise: str, wrist: str = "look") -> None:
    """Capture the scene unless this folder already holds the same capture (a kept work folder)."""
    from omnimanip_cli.sim.capture import capture

    key = {"task": task, "seed": seed, "elevation": elevation, "image_size": list(image_size),
           "depth_noise": depth_noise, "wrist": wrist}
    path = Path(run_root) / CAPTURE_KEY
    if path.is_file() and json.loads(path.read_text()) == key and (Path(run_root) / "sim/ground_truth.json").is_file():
        return
    capture(task, seed, run_root, elevation=elevation, image_size=image_size, depth_noise=depth_noise, wrist=wrist)
    path.write_text(json.dumps(key))


# ------------------------------------------------------------------ scoring one constraint


def _world(T: np.ndarray, prim: Primitive) -> tuple[np.ndarray, np.ndarray]:
    return T[:3, :3] @ np.asarray(prim.p, float) + T[:3, 3], T[:3, :3] @ np.asarray(prim.v, float)


def _direction_error(gt: dict[str, Any], target: DirectionTarget, v: np.ndarray, p_active: np.ndarray | None
                     ) -> tuple[float, bool]:
    """(angle to the true direction in degrees, within tolerance)."""
    true, line = expected_direction(gt, target, p_active)
    err = angle_deg(v, true)
    if line:
        err = min(err, 180.0 - err)
    tol = APPROACH_TOL_DEG if isinstance(target, Approach) else DIRECTION_TOL_DEG
    return err, err <= tol


def _line_distance_cm(point: np.ndarray, origin: np.ndarray, axis: np.ndarray) -> float:
    d = point - origin
    axis = axis / np.linalg.norm(axis)
    return 100.0 * float(np.linalg.norm(d - (d @ axis) * axis))


# what score_constraint says of a constraint (None where it could not say)
CONSTRAINT_KEYS = ("constraint", "constraint_kind", "provenance", "active_point", "passive_point", "active_direction",
                   "passive_direction", "active_err_cm", "passive_err_cm", "active_near", "passive_near",
                   "active_dir_err_deg", "passive_dir_err_deg", "motion_dir_err_deg", "motion_type", "axis_err_deg",
                   "sense_right", "axis_offset_cm", "points_ok", "direction_right", "plan_correct", "missing")


def score_constraint(gt: dict[str, Any], truth: StageTruth, c: Constraint,
                     poses: dict[str, np.ndarray]) -> dict[str, Any]:
    """The metrics of one constraint against the stage's answer key. ``poses``: plan label -> perceived
    T_world_canon of that object. A primitive of the wrong kind (the gripper where an object point is
    expected) or an object without a pose leaves its metric None and ``missing`` says why."""
    rec: dict[str, Any] = {**dict.fromkeys(CONSTRAINT_KEYS), "constraint": c.id, "constraint_kind": c.kind,
                           "provenance": c.provenance, "active_point": c.active.point, "passive_point": c.passive.point,
                           "active_direction": c.active.direction, "passive_direction": c.passive.direction}
    missing: list[str] = []
    world: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for role in ("active", "passive"):
        prim: Primitive = getattr(c, role)
        if prim.object is not None:
            if prim.object in poses:
                world[role] = _world(poses[prim.object], prim)
            else:
                missing.append(f"{role}: no perceived pose of {prim.object!r}")
    p_active = world["active"][0] if "active" in world else None
    points_ok = True
    for role, targets in (("active", truth.active_points), ("passive", truth.passive_points)):
        if not targets:
            continue
        if role not in world:
            points_ok = False
            missing.append(f"{role} point: the primitive has no object point")
            continue
        err, near = point_error_m(gt, targets, world[role][0])
        rec[f"{role}_err_cm"], rec[f"{role}_near"] = round(100.0 * err, 3), near
        points_ok &= 100.0 * err <= POINT_TOL_CM
    directions_ok = True
    for role, target in (("active", truth.active_direction), ("passive", truth.passive_direction)):
        if target is None:
            continue
        if role not in world:
            directions_ok = False
            missing.append(f"{role} direction: the primitive has no object direction")
            continue
        err, ok = _direction_error(gt, target, world[role][1], p_active)
        rec[f"{role}_dir_err_deg"] = round(err, 3)
        directions_ok &= ok
    if truth.motion is not None:
        if c.motion is None:
            directions_ok = False
            missing.append(f"motion: the constraint has none (expected a {truth.motion.type})")
        else:
            axis = np.asarray(c.motion.axis, float)
            true = axis_vector(gt, truth.motion.direction)
            moved = axis * (1.0 if c.motion.travel >= 0 else -1.0)
            motion_err = angle_deg(moved, true)
            rec["motion_dir_err_deg"] = round(motion_err, 3)
            rec["axis_err_deg"] = round(min(motion_err, 180.0 - motion_err), 3)
            rec["sense_right"] = bool(motion_err < 90.0)
            rec["motion_type"] = c.motion.type
            if truth.motion.through is not None:
                on_axis = part_position(gt, truth.motion.through.object, truth.motion.through.part)
                rec["axis_offset_cm"] = round(_line_distance_cm(on_axis, np.asarray(c.motion.origin, float), axis), 3)
            directions_ok &= motion_err <= DIRECTION_TOL_DEG and c.motion.type == truth.motion.type
    rec["points_ok"] = bool(points_ok)
    rec["direction_right"] = bool(directions_ok)
    rec["plan_correct"] = bool(points_ok and directions_ok)
    rec["missing"] = "; ".join(missing) or None
    return rec


# ------------------------------------------------------------------ scoring one run


STAGE_METRICS = (*CONSTRAINT_KEYS, "direction_rank", "correct_rank", "candidates", "rrc_iterations", "rrc_s",
                 "accepted_phase")


def failed_stage(task: str, seed: int, index: int, truth: StageTruth, reason: str) -> dict[str, Any]:
    """The record of a stage that could not be scored: every metric None (counted as failed)."""
    return {"task": task, "seed": seed, "stage": index, "action": truth.action, "kind": truth.kind,
            "expects": _expects(truth), **{k: None for k in STAGE_METRICS}, "plan_correct": False,
            "direction_right": False, "points_ok": False, "failure": reason}


def _expects(truth: StageTruth) -> dict[str, int | bool]:
    return {"active_point": bool(truth.active_points), "passive_point": bool(truth.passive_points),
            "motion": truth.motion is not None}


def _label_poses(run: RunDir) -> dict[str, np.ndarray]:
    path = run.stage_dir("canonicalize") / "poses.json"
    if not path.is_file():
        return {}
    plan = read_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact)
    poses = read_artifact(path, PosesArtifact)
    by_id = {p.instance_id: np.asarray(p.T_world_canon, float) for p in poses.objects}
    return {o.label: by_id[o.instance_id] for o in plan.objects if o.instance_id in by_id}


def score_run(run_root: Path, task: str, seed: int, *, with_rrc: bool, error: str | None = None
              ) -> tuple[list[dict[str, Any]], bool | None]:
    """Stage records of one (partly) finished run, and whether its plan matches the expected stages."""
    run = RunDir(run_root)
    gt = read_ground_truth(run.sim_dir)
    key = TRUTH[task]
    expected = expected_stages(gt) or []
    if len(expected) != len(key):
        raise ValueError(f"{task}: the answer key has {len(key)} stage(s), the simulator expects {len(expected)}")
    plan_path = run.stage_dir("segment") / "task_plan.json"
    if not plan_path.is_file():
        return [failed_stage(task, seed, i, t, f"no plan ({error or 'segment wrote no task_plan.json'})")
                for i, t in enumerate(key)], False
    plan = read_artifact(plan_path, TaskPlanArtifact)
    _, instance_to_gt = match_instances(run, gt)
    label_to_gt = {o.label: instance_to_gt.get(o.instance_id) for o in plan.objects}
    stages = sorted(plan.stages, key=lambda s: s.index)
    got = [(label_to_gt.get(s.active) if s.active else None, label_to_gt.get(s.passive) if s.passive else None)
           for s in stages]
    plan_matches = got == expected
    constraints_path = run.stage_dir("primitives") / "constraints.json"
    constraints = read_artifact(constraints_path, ConstraintsArtifact) if constraints_path.is_file() else None
    rrc_path = run.stage_dir("rrc") / "rrc.json"
    rrc = read_artifact(rrc_path, RRCArtifact) if with_rrc and rrc_path.is_file() else None
    poses = _label_poses(run)
    records = []
    for i, truth in enumerate(key):
        reason = _stage_mismatch(i, stages, got, expected)
        if reason is None and constraints is None:
            reason = f"primitives did not run ({error or 'no constraints.json'})"
        if reason is not None:
            records.append(failed_stage(task, seed, i, truth, reason))
            continue
        assert constraints is not None
        cands = next((s.candidates for s in constraints.stages if s.stage_index == stages[i].index), None)
        if not cands:
            records.append(failed_stage(task, seed, i, truth, "primitives: no constraints for this stage"))
            continue
        scored = [score_constraint(gt, truth, c, poses) for c in cands]
        extra: dict[str, Any] = {}
        if with_rrc:
            st = next((s for s in rrc.stages if s.stage_index == stages[i].index), None) if rrc else None
            if st is None or st.accepted is None:
                why = (st.reason if st is not None else
                       f"did not run ({error or 'no rrc.json'})" if rrc is None else "did not run (an earlier "
                       "stage failed)")
                rec = failed_stage(task, seed, i, truth, f"rrc: {why}")
                if st is not None:
                    rec.update(rrc_iterations=len(st.iterations), rrc_s=round(sum(it.seconds for it in
                                                                                    st.iterations), 3))
                records.append(rec)
                continue
            chosen = score_constraint(gt, truth, st.accepted, poses)
            last = st.iterations[-1] if st.iterations else None
            extra = {"rrc_iterations": len(st.iterations), "rrc_s": round(sum(it.seconds for it in st.iterations), 3),
                     "accepted_phase": last.phase if last else None}
        else:
            chosen = scored[0]
        records.append({"task": task, "seed": seed, "stage": i, "action": truth.action, "kind": truth.kind,
                        "expects": _expects(truth), **chosen, **extra, "candidates": len(cands),
                        "direction_rank": next((k + 1 for k, s in enumerate(scored) if s["direction_right"]), None),
                        "correct_rank": next((k + 1 for k, s in enumerate(scored) if s["plan_correct"]), None),
                        "failure": None})
    return records, plan_matches


def _stage_mismatch(i: int, stages: Sequence[Any], got: list[tuple[str | None, str | None]],
                    expected: list[tuple[str | None, str | None]]) -> str | None:
    if i >= len(stages):
        return f"plan: {len(stages)} stage(s), expected {len(expected)}"
    if got[i] != expected[i]:
        return (f"plan: stage {i} ({stages[i].action}) acts on {got[i][0] or 'gripper'} -> {got[i][1]}, expected "
                f"{expected[i][0] or 'gripper'} -> {expected[i][1]}")
    return None


# ------------------------------------------------------------------ summaries


def _rate(values: Sequence[Any]) -> float | None:
    return float(np.mean([bool(v) for v in values])) if values else None


def _stat(values: Sequence[float | None]) -> dict[str, Any]:
    known = [float(v) for v in values if v is not None]
    return {"median": median(values), "p90": p90(values), "mean": float(np.mean(known)) if known else None,
            "n": len(known), "failures": len(values) - len(known)}


def summarise_stages(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Point errors (active and passive pooled; an expected point that was not chosen is a failure), rates
    over every stage (a failed stage counts as not right), articulation axis errors, RRC iterations."""
    points: list[float | None] = []
    for r in records:
        for role in ("active", "passive"):
            if r["expects"][f"{role}_point"]:
                points.append(r.get(f"{role}_err_cm"))
    articulated = [r for r in records if r["expects"]["motion"]]
    axis = [r.get("axis_err_deg") for r in articulated]
    out: dict[str, Any] = {
        "stages": len(records), "failures": sum(r.get("failure") is not None for r in records),
        "point_err_cm": _stat(points),
        "points_within_tol": _rate([v is not None and v <= POINT_TOL_CM for v in points]),
        "direction_top1": _rate([r.get("direction_right") for r in records]),
        "plan_correct": _rate([r.get("plan_correct") for r in records]),
        "articulated": len(articulated), "axis_err_deg": _stat(axis),
        "axis_within_10deg": _rate([v is not None and v <= AXIS_TARGET_DEG for v in axis]),
        "sense_right": _rate([r.get("sense_right") for r in articulated]),
        "axis_offset_cm": _stat([r.get("axis_offset_cm") for r in articulated if r.get("motion_type") != "line"
                                 and r.get("failure") is None]),
        "correct_rank": _stat([r.get("correct_rank") for r in records]),
        "rrc_iterations": _stat([r.get("rrc_iterations") for r in records if r.get("rrc_iterations") is not None]),
        "rrc_s": _stat([r.get("rrc_s") for r in records if r.get("rrc_s") is not None]),
        "by_kind": {k: {"stages": len(sub), "plan_correct": _rate([r.get("plan_correct") for r in sub]),
                        "direction_top1": _rate([r.get("direction_right") for r in sub])}
                    for k in ("grasp", "object", "articulated") if (sub := [r for r in records if r["kind"] == k])},
    }
    return out


def summarise_captures(captures: Sequence[dict[str, Any]]) -> dict[str, Any]:
    prim = [c.get("primitives_s") for c in captures]
    return {"captures": len(captures), "errors": sum(bool(c.get("error")) for c in captures),
            "plans_matching": int(sum(bool(c.get("plan_matches")) for c in captures)),
            "primitives_s": {**_stat(prim), "max": max((v for v in prim if v is not None), default=None),
                             "within_1s": _rate([v is not None and v <= 1.0 for v in prim])},
            "rrc_stage_s": _stat([c.get("rrc_stage_s") for c in captures if "rrc_stage_s" in c])}


def summarise(captures: Sequence[dict[str, Any]], stages: Sequence[dict[str, Any]]) -> dict[str, Any]:
    return {**summarise_captures(captures), **summarise_stages(stages)}


# ------------------------------------------------------------------ the evaluation


def evaluate_case(task: str, seed: int, run_root: Path, *, elevation: float, image_size: tuple[int, int],
                  config: RunConfig, depth_noise: str, with_rrc: bool, wrist: str = "look"
                  ) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    ensure_capture(task, seed, run_root, elevation=elevation, image_size=image_size, depth_noise=depth_noise,
                   wrist=wrist)
    seconds, error = run_stages(run_root, config, with_rrc)
    stages, plan_matches = score_run(run_root, task, seed, with_rrc=with_rrc, error=error)
    cap: dict[str, Any] = {"task": task, "seed": seed, "error": error, "plan_matches": plan_matches,
                           "primitives_s": seconds.get("primitives"), "seconds": seconds}
    if with_rrc:
        cap["rrc_stage_s"] = seconds.get("rrc")
    return cap, stages


def evaluate(tasks: Sequence[str], seeds: Sequence[int], *, elevation: float = 45.0,
             image_size: tuple[int, int] = (320, 240), config: RunConfig | None = None,
             depth_noise: str = "realsense", with_rrc: bool = False, workdir: Path | None = None,
             wrist: str = "look", progress: Callable[[dict[str, Any], list[dict[str, Any]]], None] = lambda c, s: None
             ) -> dict[str, Any]:
    """Capture and stage records per (task, seed), a summary per task and overall. ``workdir``: keep the runs
    there (named by task, seed, elevation, noise and size) and reuse what is up to date on the next call."""
    config = config or RunConfig()
    config = config.model_copy(update={"viz": config.viz.model_copy(update={"enabled": False})})
    captures: list[dict[str, Any]] = []
    stages: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="omnimanip-eval-") as tmp:
        root = Path(workdir) if workdir is not None else Path(tmp)
        for task in tasks:
            for seed in seeds:
                run_root = root / f"{task}_{seed}_e{elevation:g}_{depth_noise}_{image_size[0]}x{image_size[1]}_{wrist}"
                t0 = time.perf_counter()
                try:
                    cap, recs = evaluate_case(task, seed, run_root, elevation=elevation, image_size=image_size,
                                              config=config, depth_noise=depth_noise, with_rrc=with_rrc, wrist=wrist)
                except Exception as e:  # a case that cannot be built or scored is a failed case, counted
                    error = f"{type(e).__name__}: {e}"
                    cap = {"task": task, "seed": seed, "error": error, "plan_matches": False, "primitives_s": None}
                    recs = [failed_stage(task, seed, i, t, f"error: {error}") for i, t in enumerate(TRUTH[task])]
                cap["wall_s"] = round(time.perf_counter() - t0, 2)
                captures.append(cap)
                stages.extend(recs)
                progress(cap, recs)
    per_task = {t: summarise([c for c in captures if c["task"] == t], [s for s in stages if s["task"] == t])
                for t in tasks}
    return {"elevation": elevation, "image_size": list(image_size), "depth_noise": depth_noise, "wrist": wrist,
            "rrc": with_rrc,
            "seeds": list(seeds), "seed_set": seed_set(seeds),
            "tolerances": {"point_cm": POINT_TOL_CM, "direction_deg": DIRECTION_TOL_DEG,
                           "approach_deg": APPROACH_TOL_DEG, "axis_target_deg": AXIS_TARGET_DEG},
            "config": {"primitives": config.section("primitives"), "rrc": config.section("rrc"),
                       "reasoner": {k: v for k, v in config.section("reasoner").items()
                                    if k in ("backend", "model", "noise", "noise_seed")}},
            "captures": captures, "stages": stages, "per_task": per_task, "overall": summarise(captures, stages)}
