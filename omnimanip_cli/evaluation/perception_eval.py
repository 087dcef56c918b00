"""``omnimanip eval perception``: capture simulated tasks, run segment, mesh and canonicalize, score them.

Per capture (task, seed) the record holds the mean over the task's ground-truth task objects of
mask IoU (instances matched by overlap), Chamfer distance (cm), up-axis and principal-axis error
(deg, modulo the object's symmetry; ``axis_err_deg`` compares the axes as lines, ``x_dir_err_deg``
also counts a flipped +x), oriented-box centre error (cm), the seconds the
three stages took, and whether task_plan.json names the right objects in the right stages.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from omnimanip_cli.artifacts.io import read_npz, read_ply
from omnimanip_cli.artifacts.models import MeshesArtifact, PosesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.evaluation.metrics import (
    angle_deg,
    axis_error_deg,
    best_instance,
    chamfer_cm,
    mask_iou,
    median,
    obb_center,
)
from omnimanip_cli.perception.oracle import read_ground_truth, sim_masks

PERCEPTION_STAGES = ("segment", "mesh", "canonicalize")
METRICS = ("mask_iou", "chamfer_cm", "up_err_deg", "axis_err_deg", "x_dir_err_deg", "center_err_cm", "seconds")


def parse_seeds(text: str) -> list[int]:
    """'0-4' -> [0, 1, 2, 3, 4]; '3' -> [3]; '0,2,5-6' -> [0, 2, 5, 6]."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-", 1)
            lo, hi = int(a), int(b)
            if hi < lo:
                raise ValueError(f"seed range {part!r} runs backwards")
            out += list(range(lo, hi + 1))
        elif part:
            out.append(int(part))
    if not out:
        raise ValueError(f"no seeds in {text!r}")
    return out


def run_perception(run_root: Path, config: RunConfig) -> tuple[float, str | None]:
    """Run the three stages in order through the stage runner; (seconds, first error or None)."""
    from omnimanip_cli.runner import execute_stage
    from omnimanip_cli.stages.registry import get_stage

    run = RunDir(run_root)
    seconds = 0.0
    for name in PERCEPTION_STAGES:
        result = execute_stage(run, get_stage(name), config)
        seconds += result.duration_s
        if result.outcome == "failed":
            return seconds, f"{name}: {(result.error or '').splitlines()[0] if result.error else 'failed'}"
    return seconds, None


def _mean(values: list[float]) -> float | None:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(vals)) if vals else None


def expected_stages(gt: dict[str, Any]) -> list[tuple[str | None, str | None]] | None:
    """(active, passive) scene object names per stage from ground_truth.json's ``expected_stages``."""
    stages = gt.get("expected_stages")
    if not isinstance(stages, list) or not stages:
        return None
    return [(s.get("active"), s.get("passive")) for s in stages]


def plan_correct(run: RunDir, gt: dict[str, Any], instance_to_gt: dict[int, str]) -> bool | None:
    """Whether task_plan.json has the simulator's stage count and, stage by stage in order, names the
    ground-truth objects it expects as active and passive (None = the gripper). Action words are the
    reasoner's vocabulary ("pull" or "open" for one stage) and are not compared. None: nothing to judge
    (no plan written, or a ground truth without ``expected_stages``)."""
    path = run.stage_dir("segment") / "task_plan.json"
    expected = expected_stages(gt)
    if not path.is_file() or expected is None:
        return None
    plan = read_artifact(path, TaskPlanArtifact)
    label_to_gt = {o.label: instance_to_gt.get(o.instance_id) for o in plan.objects}

    def gt_name(label: str | None) -> str | None:
        return None if label is None else label_to_gt.get(label) or f"?{label}"

    got = [(gt_name(s.active), gt_name(s.passive)) for s in sorted(plan.stages, key=lambda s: s.index)]
    return got == expected


def score_run(run_root: Path, task: str) -> dict[str, Any]:
    """Metrics of one finished (or partly finished) run against RUN/sim/."""
    run = RunDir(run_root)
    gt = read_ground_truth(run.sim_dir)
    seg_dir = run.stage_dir("segment")
    cams = [p.stem[len("masks_"):] for p in sorted(seg_dir.glob("masks_*.npz"))]
    truth = sim_masks(run.sim_dir, cams) if cams else {}
    pred = {c: read_npz(seg_dir / f"masks_{c}.npz", "labels", ndim=2) for c in cams}
    meshes = read_artifact(run.stage_dir("mesh") / "meshes.json", MeshesArtifact) \
        if (run.stage_dir("mesh") / "meshes.json").is_file() else None
    poses = read_artifact(run.stage_dir("canonicalize") / "poses.json", PosesArtifact) \
        if (run.stage_dir("canonicalize") / "poses.json").is_file() else None
    instance_to_gt: dict[int, str] = {}
    for obj in gt["objects"]:
        iid = best_instance(pred, truth, int(obj["label"])) if pred else None
        if iid is not None and iid not in instance_to_gt:
            instance_to_gt[iid] = obj["name"]
    per_object: dict[str, list[float]] = {k: [] for k in METRICS[:-1]}
    for obj in gt["objects"]:
        if obj.get("role") != "task":
            continue
        label = int(obj["label"])
        iid = best_instance(pred, truth, label) if pred else None
        t_masks = {c: truth[c] == label for c in truth}
        per_object["mask_iou"].append(0.0 if iid is None else mask_iou({c: pred[c] == iid for c in pred}, t_masks))
        if iid is None:
            continue
        gt_mesh = trimesh.load(run.sim_dir / obj["mesh"], file_type="ply", process=False) if obj.get("mesh") else None
        entry = next((m for m in meshes.meshes if m.instance_id == iid and m.file), None) if meshes else None
        mesh = None
        if entry is not None:
            v, f = read_ply(run.root / entry.file)
            mesh = trimesh.Trimesh(v, f, process=False)
            if gt_mesh is not None:
                per_object["chamfer_cm"].append(chamfer_cm(mesh, gt_mesh))
        pose = next((p for p in poses.objects if p.instance_id == iid), None) if poses else None
        if pose is not None:
            T = np.asarray(pose.T_world_canon, float)
            T_gt = np.asarray(obj["canonical_frame"]["T_world_canonical"], float)
            per_object["up_err_deg"].append(angle_deg(T[:3, 2], T_gt[:3, 2]))
            symmetry = str(obj["canonical_frame"].get("symmetry", "none"))
            per_object["axis_err_deg"].append(axis_error_deg(T[:3, 0], T_gt[:3, 0], T_gt[:3, 2], symmetry))
            per_object["x_dir_err_deg"].append(axis_error_deg(T[:3, 0], T_gt[:3, 0], T_gt[:3, 2], symmetry,
                                                              directed=True))
            if mesh is not None and gt_mesh is not None:
                c_pred = obb_center(T, np.asarray(mesh.vertices))
                c_true = obb_center(T_gt, np.asarray(gt_mesh.vertices))
                per_object["center_err_cm"].append(100.0 * float(np.linalg.norm(c_pred - c_true)))
    record: dict[str, Any] = {k: _mean(v) for k, v in per_object.items()}
    record["plan_correct"] = plan_correct(run, gt, instance_to_gt)
    return record


def evaluate_case(task: str, seed: int, workdir: Path, *, elevation: float, image_size: tuple[int, int], depth_noise: str = "realsense",
                  config: RunConfig) -> dict[str, Any]:
    from omnimanip_cli.sim.capture import capture

    run_root = Path(workdir) / f"{task}_{seed}"
    capture(task, seed, run_root, elevation=elevation, image_size=image_size, depth_noise=depth_noise)
    seconds, error = run_perception(run_root, config)
    record: dict[str, Any] = {"task": task, "seed": seed, "elevation": elevation}
    if error:  # an error record: no metric of a stage that did not finish is folded into the medians
        # but a plan that was never written (segment failed, e.g. a noun matched nothing) is a wrong plan
        plan_written = (run_root / "segment" / "task_plan.json").is_file()
        plan = score_run(run_root, task)["plan_correct"] if plan_written else False
        record.update({k: None for k in METRICS}, plan_correct=plan, error=error)
    else:
        record.update(score_run(run_root, task))
    record["seconds"] = round(seconds, 3)
    return record


def summarise(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Medians of every metric over the captures that ran through, the failures (error records) counted
    apart (a failed capture is not an IoU of 0), and the share of correct plans over every capture that
    got as far as planning: a failure before a plan was written counts as a wrong plan."""
    ok = [r for r in records if not r.get("error")]
    overall: dict[str, Any] = {k: median([r.get(k) for r in ok]) for k in METRICS}
    plans = [r["plan_correct"] for r in records if r.get("plan_correct") is not None]
    overall["plan_accuracy"] = float(np.mean(plans)) if plans else None
    overall["captures"] = len(records)
    overall["failures"] = len(records) - len(ok)
    return overall


def evaluate(tasks: Sequence[str], seeds: Sequence[int], *, elevation: float = 45.0,
             image_size: tuple[int, int] = (320, 240), config: RunConfig | None = None,
             workdir: Path | None = None, progress: Callable[[dict[str, Any]], None] = lambda r: None
             ) -> dict[str, Any]:
    """Records per (task, seed), a summary per task and an overall summary."""
    config = config or RunConfig()
    config = config.model_copy(update={"viz": config.viz.model_copy(update={"enabled": False})})
    records: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="omnimanip-eval-") as tmp:
        root = Path(workdir) if workdir is not None else Path(tmp)
        for task in tasks:
            for seed in seeds:
                t0 = time.perf_counter()
                try:
                    rec = evaluate_case(task, seed, root, elevation=elevation, image_size=image_size, config=config)
                except Exception as e:  # a capture that cannot be built counts as a failed case
                    rec = {"task": task, "seed": seed, "elevation": elevation, "error": f"{type(e).__name__}: {e}",
                           **{k: None for k in METRICS}, "plan_correct": None}
                rec["wall_s"] = round(time.perf_counter() - t0, 2)
                records.append(rec)
                progress(rec)
    per_task = {t: summarise([r for r in records if r["task"] == t]) for t in tasks}
    return {"elevation": elevation, "image_size": list(image_size), "records": records, "per_task": per_task,
            "overall": summarise(records)}
