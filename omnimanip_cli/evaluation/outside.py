"""``omnimanip eval outside``: captures from another simulator (the shared outside layout), run to canonicalize.

A capture folder holds, per camera C, ``rgb_C.png``, ``depth_C.npy``, ``cam_C.json`` (the files
``omnimanip init`` reads) and ``mask_C.npy`` (the body id per pixel, ground truth), plus
``instruction.txt`` and ``ground_truth.json`` (``metaworld.obj_pos``: the manipulated object's
position; ``bodies`` with their root object and visual box; ``mask_legend``: value -> body, root,
category). Per capture the record says whether segment succeeded, the plan, whether a plan object's
mask covers the manipulated object (``obj_pos`` projected into the cameras where it is in view), and
the mask IoU of that plan object against the ground-truth mask of the object's root (all its bodies).
Ground truth is read here only, after the stages ran; no stage sees it.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from omnimanip_cli.artifacts.io import read_json, read_npz
from omnimanip_cli.artifacts.models import InstancesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.evaluation.metrics import mask_iou

VISIBLE_DEPTH = 0.06  # in view when the surface at its pixel is no nearer than this (obj_pos lies inside a handle), m
COVER_RADIUS = 2  # pixels around the projection that count for coverage (a handle a few pixels wide)


def capture_folders(root: Path) -> list[Path]:
    """Every folder under ``root`` (itself included) that holds an instruction and camera files, sorted."""
    root = Path(root)
    if not root.is_dir():
        raise BadInputError(root, "not a folder of outside captures")
    found = sorted({p.parent for p in root.rglob("instruction.txt") if any(p.parent.glob("cam_*.json"))})
    if not found:
        raise BadInputError(root, "holds no capture (a folder with instruction.txt and cam_<name>.json files)")
    return found


def cameras_of(folder: Path) -> list[str]:
    return sorted(p.stem[len("cam_"):] for p in folder.glob("cam_*.json"))


def import_folder(folder: Path, run_root: Path) -> None:
    """``omnimanip init`` of one capture folder into ``run_root``."""
    from omnimanip_cli.artifacts.capture_import import import_capture

    cams = cameras_of(folder)
    import_capture(run_root, rgb=[folder / f"rgb_{c}.png" for c in cams],
                   depth=[folder / f"depth_{c}.npy" for c in cams], camera=[folder / f"cam_{c}.json" for c in cams],
                   instruction=(folder / "instruction.txt").read_text().strip(), camera_names=cams)


def _project(point: np.ndarray, cam: dict[str, Any]) -> tuple[int, int, float] | None:
    from omnimanip_cli.geometry import camera

    uv, z = camera.project(np.asarray(point, float)[None, :], np.asarray(cam["K"], float),
                           np.asarray(cam["T_world_cam"], float))
    u, v = int(round(float(uv[0, 0]))), int(round(float(uv[0, 1])))
    if z[0] <= 0 or not (0 <= u < int(cam["width"]) and 0 <= v < int(cam["height"])):
        return None
    return u, v, float(z[0])


def manipulated_root(gt: dict[str, Any], obj_pos: np.ndarray) -> str | None:
    """The root object of the body whose visual box holds ``obj_pos`` (the smallest such), else the nearest."""
    best: tuple[tuple[float, float], str] | None = None
    for body in gt.get("bodies", []):
        box = body.get("visual_aabb_world")
        if not box or body.get("category") != "object":
            continue
        lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
        outside = float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - obj_pos, obj_pos - hi))))
        key = (round(outside, 4), float(np.prod(np.maximum(hi - lo, 1e-6))))
        if best is None or key < best[0]:
            best = (key, body.get("root") or body.get("name"))
    return best[1] if best else None


def root_values(gt: dict[str, Any], root: str) -> list[int]:
    """Mask values of every body of ``root`` (the ground-truth mask of the object)."""
    return [int(v) for v, leg in gt.get("mask_legend", {}).items() if leg.get("root") == root]


def score_capture(folder: Path, run_root: Path) -> dict[str, Any]:
    """Plan, coverage of the manipulated object and its mask IoU for one capture that ran (or failed)."""
    gt = read_json(folder / "ground_truth.json")
    obj_pos = np.asarray(gt["metaworld"]["obj_pos"][0], float)
    seg = run_root / "segment"
    rec: dict[str, Any] = {"plan": None, "objects": None, "covers": None, "covered_by": None, "mask_iou": None,
                           "unverified": []}
    plan_path = seg / "task_plan.json"
    if not plan_path.is_file():
        return rec
    plan = read_artifact(plan_path, TaskPlanArtifact)
    rec["plan"] = [{"action": str(s.action), "active": s.active, "passive": s.passive, "part": s.part,
                    "location": None if s.location is None else s.location.model_dump(mode="json")}
                   for s in plan.stages]
    rec["objects"] = {o.label: o.instance_id for o in plan.objects}
    rec["unverified"] = [o.label for o in plan.objects if o.unverified]
    plan_ids = {o.instance_id: o.label for o in plan.objects}
    root = manipulated_root(gt, obj_pos)
    values = root_values(gt, root) if root else []
    pred: dict[str, np.ndarray] = {}
    truth: dict[str, np.ndarray] = {}
    hits: dict[int, int] = {}
    in_view = 0
    for c in cameras_of(folder):
        labels = read_npz(seg / f"masks_{c}.npz", "labels", ndim=2)
        pred[c] = labels
        truth[c] = np.isin(np.load(folder / f"mask_{c}.npy"), values)
        cam = read_json(folder / f"cam_{c}.json")
        at = _project(obj_pos, cam)
        if at is None:
            continue
        u, v, z = at
        depth = np.load(folder / f"depth_{c}.npy")
        if not (depth[v, u] <= 0 or depth[v, u] >= z - VISIBLE_DEPTH):
            continue  # something stands in front of it in this camera
        in_view += 1
        win = labels[max(0, v - COVER_RADIUS): v + COVER_RADIUS + 1, max(0, u - COVER_RADIUS): u + COVER_RADIUS + 1]
        for iid in np.unique(win):
            if int(iid) in plan_ids:
                hits[int(iid)] = hits.get(int(iid), 0) + int((win == iid).sum())
    rec["obj_pos_in_view"] = in_view
    rec["root"] = root
    if hits:
        iid = max(hits, key=hits.get)
        rec["covers"], rec["covered_by"] = True, plan_ids[iid]
    else:
        rec["covers"] = False
        # the plan object overlapping the ground-truth object most, for the IoU
        votes = {i: sum(int((pred[c][truth[c]] == i).sum()) for c in pred) for i in plan_ids}
        iid = max(votes, key=votes.get) if votes and max(votes.values()) > 0 else None
    if iid is not None and values:
        rec["mask_iou"] = round(mask_iou({c: pred[c] == iid for c in pred}, truth), 4)
    inst = read_artifact(seg / "instances.json", InstancesArtifact)
    rec["instances"] = len(inst.instances)
    return rec


def evaluate_outside(root: Path, config: RunConfig, workdir: Path | None = None,
                     progress: Callable[[dict[str, Any]], None] = lambda r: None) -> dict[str, Any]:
    """Records per capture under ``root`` and a summary (counts over every capture, failures included)."""
    from omnimanip_cli.evaluation.perception_eval import run_perception

    config = config.model_copy(update={"viz": config.viz.model_copy(update={"enabled": False})})
    records: list[dict[str, Any]] = []
    folders = capture_folders(root)
    with tempfile.TemporaryDirectory(prefix="omnimanip-outside-") as tmp:
        base = Path(workdir) if workdir is not None else Path(tmp)
        for folder in folders:
            name = str(folder.relative_to(root)) if folder != Path(root) else folder.name
            run_root = base / name.replace("/", "__")
            t0 = time.perf_counter()
            rec: dict[str, Any] = {"capture": name, "instruction": (folder / "instruction.txt").read_text().strip()}
            try:
                import_folder(folder, run_root)
                seconds, error = run_perception(run_root, config)
                rec["segment_ok"] = (run_root / "segment" / "instances.json").is_file()
                rec["error"] = error
                rec.update(score_capture(folder, run_root))
            except Exception as e:  # a capture that cannot be imported or scored counts as a failure
                rec.update(segment_ok=False, error=f"{type(e).__name__}: {e}", plan=None, covers=False, mask_iou=None)
            rec["to_canonicalize"] = rec.get("error") is None
            rec["wall_s"] = round(time.perf_counter() - t0, 2)
            records.append(rec)
            progress(rec)
    n = len(records)
    ious = [r["mask_iou"] for r in records if r.get("mask_iou") is not None]
    summary = {"captures": n,
               "segment_ok": sum(bool(r.get("segment_ok")) for r in records),
               "to_canonicalize": sum(bool(r.get("to_canonicalize")) for r in records),
               "planned": sum(r.get("plan") is not None for r in records),
               "covers": sum(bool(r.get("covers")) for r in records),
               "success": sum(bool(r.get("to_canonicalize") and r.get("covers")) for r in records),
               "median_mask_iou": float(np.median(ious)) if ious else None}
    return {"dir": str(root), "records": records, "summary": summary}


def plan_text(plan: list[dict[str, Any]] | None) -> str:
    """One line per plan: action(active -> passive[part]) @location."""
    if not plan:
        return "-"
    out = []
    for s in plan:
        who = f"{s['active']} -> " if s["active"] else ""
        part = f"[{s['part']}]" if s["part"] else ""
        loc = s.get("location")
        at = "" if not loc else f" @{loc['name']}" + ("" if loc.get("position") else " (no marker)")
        out.append(f"{s['action']}({who}{s['passive'] or '-'}{part}){at}")
    return ", ".join(out)
