"""``omnimanip eval perception``: capture simulated scenes, run segment, mesh and canonicalize, score them.

Two kinds of records:
- one per capture (task, seed): the seconds the three stages took, the first stage error, and whether
  task_plan.json names the right ground-truth objects in the right stages (``plan_correct``; a capture
  whose segment failed before writing a plan is a wrong plan);
- one per scored object: every task object of the scene (with its role in the expected plan), and in
  eval-only scenes every object that does not stand upright. Ground-truth objects are matched to
  instances one to one (Hungarian assignment on mask IoU pooled over cameras). Metrics: mask IoU,
  Chamfer distance (cm), up-axis error, principal-axis error modulo the object's symmetry
  (``axis_err_deg`` compares axes as lines, ``x_dir_err_deg`` counts a flipped +x), the rotation error
  of the whole canonical frame modulo the object's symmetry (``rot_err_deg``), the predicted symmetry
  class against the true one, and the oriented-box centre error (cm). An object with no mask, mesh or
  pose gets None for what depends on it and a ``missing`` reason; the summaries count it as a failure
  of that metric beside the median, never drop it.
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
from omnimanip_cli.artifacts.models import InstancesArtifact, MeshesArtifact, PosesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.evaluation.metrics import (
    angle_deg,
    axis_error_deg,
    chamfer_cm,
    mask_iou,
    match_one_to_one,
    median,
    obb_center,
    p90,
    rotation_error_deg,
    true_symmetry_class,
)
from omnimanip_cli.evaluation.seeds import seed_set
from omnimanip_cli.perception.oracle import read_ground_truth, sim_masks

PERCEPTION_STAGES = ("segment", "mesh", "canonicalize")
# object metrics: name -> whether higher is better
OBJECT_METRICS: dict[str, bool] = {"mask_iou": True, "chamfer_cm": False, "up_err_deg": False,
                                   "axis_err_deg": False, "x_dir_err_deg": False, "rot_err_deg": False,
                                   "center_err_cm": False}
ROTATION_PASS_DEG = 10.0
UPRIGHT_TOLERANCE_DEG = 10.0  # an object whose canonical z is further from the world's up is not upright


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


def expected_stages(gt: dict[str, Any]) -> list[tuple[str | None, str | None]] | None:
    """(active, passive) scene object names per stage from ground_truth.json's ``expected_stages``."""
    stages = gt.get("expected_stages")
    if not isinstance(stages, list) or not stages:
        return None
    return [(s.get("active"), s.get("passive")) for s in stages]


def expected_roles(gt: dict[str, Any]) -> dict[str, str]:
    """Scene object name -> role in the expected plan: active, passive or both (as task_plan.json says)."""
    seen: dict[str, set[str]] = {}
    for active, passive in expected_stages(gt) or []:
        if active:
            seen.setdefault(active, set()).add("active")
        if passive:
            seen.setdefault(passive, set()).add("passive")
    return {name: "both" if len(r) == 2 else r.pop() for name, r in seen.items()}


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


def _read_if(path: Path, model: type) -> Any:
    return read_artifact(path, model) if path.is_file() else None


def _canonical_mesh(mesh: trimesh.Trimesh, T: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh((np.asarray(mesh.vertices) - T[:3, 3]) @ T[:3, :3], mesh.faces, process=False)


def upright(T_world_canonical: np.ndarray) -> bool:
    return angle_deg(np.asarray(T_world_canonical, float)[:3, 2], [0.0, 0.0, 1.0]) <= UPRIGHT_TOLERANCE_DEG


def _instance_masks(run: RunDir) -> tuple[InstancesArtifact | None, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(instances.json, the simulator's masks, segment's masks) per camera segment wrote masks for."""
    seg_dir = run.stage_dir("segment")
    instances = _read_if(seg_dir / "instances.json", InstancesArtifact)
    cams = [p.stem[len("masks_"):] for p in sorted(seg_dir.glob("masks_*.npz"))] if instances else []
    truth = sim_masks(run.sim_dir, cams) if cams else {}
    pred = {c: read_npz(seg_dir / f"masks_{c}.npz", "labels", ndim=2) for c in cams}
    return instances, truth, pred


def _matches(gt: dict[str, Any], instances: InstancesArtifact | None, truth: dict[str, np.ndarray],
             pred: dict[str, np.ndarray]) -> tuple[dict[int, tuple[int, float]], dict[int, str]]:
    objects = gt["objects"]
    instance_ids = [i.id for i in instances.instances] if instances else []
    matches = match_one_to_one(pred, truth, [int(o["label"]) for o in objects], instance_ids)
    instance_to_gt = {iid: o["name"] for o in objects if (m := matches.get(int(o["label"]))) for iid in [m[0]]}
    return matches, instance_to_gt


def match_instances(run: RunDir, gt: dict[str, Any]) -> tuple[dict[int, tuple[int, float]], dict[int, str]]:
    """Ground-truth label -> (instance id, IoU), and instance id -> ground-truth object name: segment's
    instances matched one to one to the simulator's objects on mask IoU (empty before segment ran)."""
    return _matches(gt, *_instance_masks(run))


def score_objects(run_root: Path) -> tuple[list[dict[str, Any]], bool | None]:
    """Object records of one finished (or partly finished) run against RUN/sim/, and plan_correct."""
    run = RunDir(run_root)
    gt = read_ground_truth(run.sim_dir)
    instances, truth, pred = _instance_masks(run)
    meshes = _read_if(run.stage_dir("mesh") / "meshes.json", MeshesArtifact)
    poses = _read_if(run.stage_dir("canonicalize") / "poses.json", PosesArtifact)
    objects = gt["objects"]
    matches, instance_to_gt = _matches(gt, instances, truth, pred)
    roles = expected_roles(gt)
    records = []
    for obj in objects:
        T_gt = np.asarray(obj["canonical_frame"]["T_world_canonical"], float)
        if obj.get("role") != "task" and upright(T_gt):
            continue  # distractors are scored only where they test what the suite cannot: not upright
        records.append(score_object(run, obj, T_gt, matches.get(int(obj["label"])), truth, pred, meshes, poses,
                                    roles.get(obj["name"])))
    return records, plan_correct(run, gt, instance_to_gt)


def score_object(run: RunDir, obj: dict[str, Any], T_gt: np.ndarray, match: tuple[int, float] | None,
                 truth: dict[str, np.ndarray], pred: dict[str, np.ndarray], meshes: MeshesArtifact | None,
                 poses: PosesArtifact | None, role: str | None) -> dict[str, Any]:
    label = int(obj["label"])
    sim_symmetry = str(obj["canonical_frame"].get("symmetry", "none"))
    gt_mesh = trimesh.load(run.sim_dir / obj["mesh"], file_type="ply", process=False) if obj.get("mesh") else None
    rec: dict[str, Any] = {"object": obj["name"], "kind": obj.get("kind"), "role": role or obj.get("role"),
                           "upright": upright(T_gt), "instance_id": None, "sim_symmetry": sim_symmetry,
                           "symmetry_true": true_symmetry_class(sim_symmetry, _canonical_mesh(gt_mesh, T_gt)
                                                                if gt_mesh is not None else None),
                           **{k: None for k in OBJECT_METRICS}, "symmetry_pred": None, "symmetry_correct": None,
                           "missing": None}
    if match is None:
        rec["missing"] = "mask: no instance overlaps it" if truth else "mask: segment wrote no masks"
        return rec
    iid = match[0]
    rec["instance_id"] = iid
    rec["mask_iou"] = mask_iou({c: pred[c] == iid for c in pred}, {c: truth[c] == label for c in truth})
    entry = next((m for m in meshes.meshes if m.instance_id == iid), None) if meshes else None
    mesh = None
    if entry is not None and entry.file:
        v, f = read_ply(run.root / entry.file)
        mesh = trimesh.Trimesh(v, f, process=False)
        if gt_mesh is not None:
            rec["chamfer_cm"] = chamfer_cm(mesh, gt_mesh)
    else:
        rec["missing"] = ("mesh: the mesh stage did not finish" if meshes is None else
                          f"mesh: {entry.flagged if entry is not None else 'no entry for its instance'}")
        return rec
    pose = next((p for p in poses.objects if p.instance_id == iid), None) if poses else None
    if pose is None:
        rec["missing"] = "pose: the canonicalize stage did not finish" if poses is None else "pose: no entry"
        return rec
    T = np.asarray(pose.T_world_canon, float)
    rec["up_err_deg"] = angle_deg(T[:3, 2], T_gt[:3, 2])
    rec["axis_err_deg"] = axis_error_deg(T[:3, 0], T_gt[:3, 0], T_gt[:3, 2], sim_symmetry)
    rec["x_dir_err_deg"] = axis_error_deg(T[:3, 0], T_gt[:3, 0], T_gt[:3, 2], sim_symmetry, directed=True)
    rec["rot_err_deg"] = rotation_error_deg(T[:3, :3], T_gt[:3, :3], sim_symmetry)
    rec["symmetry_pred"] = pose.symmetry
    if rec["symmetry_true"] is not None:
        rec["symmetry_correct"] = pose.symmetry == rec["symmetry_true"]
    if gt_mesh is not None:
        c_pred = obb_center(T, np.asarray(mesh.vertices))
        c_true = obb_center(T_gt, np.asarray(gt_mesh.vertices))
        rec["center_err_cm"] = 100.0 * float(np.linalg.norm(c_pred - c_true))
    return rec


def resolve_task(task: str) -> Any:
    """A task id of the suite, or of the eval-only scenes (``non_upright``)."""
    from omnimanip_cli.sim.pose_scenes import EVAL_SCENES, eval_scene

    return eval_scene(task) if task in EVAL_SCENES else task


def evaluate_case(task: str, seed: int, workdir: Path, *, elevation: float, image_size: tuple[int, int],
                  config: RunConfig, depth_noise: str = "realsense", wrist: str = "look"
                  ) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """(capture record, object records) of one task and seed."""
    from omnimanip_cli.sim.capture import capture

    run_root = Path(workdir) / f"{task}_{seed}"
    capture(resolve_task(task), seed, run_root, elevation=elevation, image_size=image_size, depth_noise=depth_noise,
            wrist=wrist)
    seconds, error = run_perception(run_root, config)
    objects, plan = score_objects(run_root)
    if plan is None and error:
        plan = False  # a failure before a plan was written is a wrong plan
    capture_rec: dict[str, Any] = {"task": task, "seed": seed, "seconds": round(seconds, 3), "plan_correct": plan,
                                   "error": error}
    for rec in objects:
        rec.update(task=task, seed=seed)
    return capture_rec, objects


def failed_objects(run_root: Path, task: str, seed: int, error: str) -> list[dict[str, Any]]:
    """Records of the scene's task objects when a case broke before it could be scored: every metric
    failed (an empty list when not even the ground truth was written)."""
    try:
        gt = read_ground_truth(RunDir(run_root).sim_dir)
    except Exception:
        return []
    roles = expected_roles(gt)
    return [{"task": task, "seed": seed, "object": o["name"], "kind": o.get("kind"),
             "role": roles.get(o["name"], o.get("role")), "upright": True, "instance_id": None,
             **{k: None for k in OBJECT_METRICS}, "symmetry_true": None, "symmetry_pred": None,
             "symmetry_correct": None, "missing": f"error: {error}"}
            for o in gt["objects"] if o.get("role") == "task"]


def summarise_objects(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Per metric: median, p90 (the value 90 percent do at least as well as), how many objects have a
    value and how many failed it (no mask, mesh or pose); the share of objects whose canonical rotation
    is within ROTATION_PASS_DEG (a failed object does not pass); symmetry accuracy."""
    out: dict[str, Any] = {"objects": len(records)}
    for key, higher in OBJECT_METRICS.items():
        values = [r.get(key) for r in records]
        out[key] = {"median": median(values), "p90": p90(values, higher_is_better=higher),
                    "n": sum(v is not None for v in values), "failures": sum(v is None for v in values)}
    rot = [r.get("rot_err_deg") for r in records]
    out["rot_within_10deg"] = (sum(v is not None and v <= ROTATION_PASS_DEG for v in rot) / len(rot)) if rot else None
    sym = [r["symmetry_correct"] for r in records if r.get("symmetry_correct") is not None]
    out["symmetry_accuracy"] = float(np.mean(sym)) if sym else None
    out["symmetry_failures"] = sum(r.get("symmetry_correct") is None for r in records)
    return out


def summarise_captures(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    plans = [r["plan_correct"] for r in records if r.get("plan_correct") is not None]
    return {"captures": len(records), "stage_failures": sum(bool(r.get("error")) for r in records),
            "plan_accuracy": float(np.mean(plans)) if plans else None,
            "plans_correct": int(sum(plans)), "seconds": median([r.get("seconds") for r in records])}


def summarise(captures: Sequence[dict[str, Any]], objects: Sequence[dict[str, Any]]) -> dict[str, Any]:
    task_objects = [o for o in objects if o.get("upright", True)]
    return {**summarise_captures(captures), **summarise_objects(task_objects),
            "not_upright": summarise_objects([o for o in objects if not o.get("upright", True)])}


def evaluate(tasks: Sequence[str], seeds: Sequence[int], *, elevation: float = 45.0,
             image_size: tuple[int, int] = (320, 240), config: RunConfig | None = None,
             depth_noise: str = "realsense", workdir: Path | None = None, wrist: str = "look",
             progress: Callable[[dict[str, Any], list[dict[str, Any]]], None] = lambda c, o: None
             ) -> dict[str, Any]:
    """Capture and object records per (task, seed), a summary per task and an overall summary."""
    config = config or RunConfig()
    config = config.model_copy(update={"viz": config.viz.model_copy(update={"enabled": False})})
    captures: list[dict[str, Any]] = []
    objects: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="omnimanip-eval-") as tmp:
        root = Path(workdir) if workdir is not None else Path(tmp)
        for task in tasks:
            for seed in seeds:
                t0 = time.perf_counter()
                try:
                    cap, objs = evaluate_case(task, seed, root, elevation=elevation, image_size=image_size,
                                              config=config, depth_noise=depth_noise, wrist=wrist)
                except Exception as e:  # a capture that cannot be built or scored is a failed case, counted
                    error = f"{type(e).__name__}: {e}"
                    cap = {"task": task, "seed": seed, "seconds": None, "plan_correct": False, "error": error}
                    objs = failed_objects(root / f"{task}_{seed}", task, seed, error)
                cap["wall_s"] = round(time.perf_counter() - t0, 2)
                captures.append(cap)
                objects.extend(objs)
                progress(cap, objs)
    per_task = {t: summarise([c for c in captures if c["task"] == t], [o for o in objects if o["task"] == t])
                for t in tasks}
    return {"elevation": elevation, "image_size": list(image_size), "depth_noise": depth_noise, "wrist": wrist,
            "seeds": list(seeds), "seed_set": seed_set(seeds), "captures": captures, "objects": objects,
            "per_task": per_task, "overall": summarise(captures, objects)}
