"""Oracle perception from a simulator's privileged files (RUN/sim/ as ``sim capture`` writes it).

Only used when an ``oracle`` backend is chosen explicitly, and by the evaluation. The folder holds
ground_truth.json (objects with ``label``, ``name``, ``canonical_frame``, ``mesh``; ``mask_labels``),
masks_<cam>.npz (key ``labels``) and one PLY per object (world frame).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from omnimanip_cli.artifacts.io import read_json, read_npz, read_ply
from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.perception.canonical import CanonicalFrame, Symmetry
from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import camera_cloud
from omnimanip_cli.perception.reconstruction import ReconstructedMesh
from omnimanip_cli.perception.segmentation import SceneSegmentation, describe

GROUND_TRUTH_SCHEMA = "omnimanip/sim_ground_truth"


def read_ground_truth(sim_dir: Path) -> dict[str, Any]:
    path = Path(sim_dir) / "ground_truth.json"
    if not path.is_file():
        raise BadInputError(path, "no simulator ground truth: oracle backends need a run made by "
                            "`omnimanip sim capture` (choose the geometric backend otherwise)")
    data = read_json(path)
    if not isinstance(data, dict) or data.get("schema") != GROUND_TRUTH_SCHEMA:
        raise BadInputError(path, f"expected schema {GROUND_TRUTH_SCHEMA!r}", field="schema")
    if not isinstance(data.get("objects"), list):
        raise BadInputError(path, "missing the list of objects", field="objects")
    return data


def gt_object(gt: dict[str, Any], label: int) -> dict[str, Any]:
    for obj in gt["objects"]:
        if int(obj.get("label", -1)) == label:
            return obj
    raise BadInputError(None, f"ground truth has no object with mask label {label}", field="objects.label")


def sim_masks(sim_dir: Path, cameras: Sequence[str]) -> dict[str, np.ndarray]:
    return {cam: read_npz(Path(sim_dir) / f"masks_{cam}.npz", "labels", ndim=2) for cam in cameras}


def match_labels(masks: dict[str, np.ndarray], truth: dict[str, np.ndarray]) -> int | None:
    """The ground-truth label covering most of a boolean instance mask over every camera (None: background)."""
    votes: dict[int, int] = {}
    for cam, m in masks.items():
        if cam not in truth or not m.any():
            continue
        values, counts = np.unique(truth[cam][m], return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist(), strict=False):
            if v:
                votes[v] = votes.get(v, 0) + c
    return max(votes, key=lambda k: (votes[k], -k)) if votes else None


def table_plane(gt: dict[str, Any]) -> Plane:
    z = float(gt.get("table_top_z", 0.0))
    return Plane(normal=np.array([0.0, 0.0, 1.0]), offset=-z, inliers=0)


def oracle_segmentation(sim_dir: Path, frames: Sequence[CameraFrame], params: GeometricSegmentParams
                        ) -> SceneSegmentation:
    """The simulator's masks and object names, with the same descriptors the geometric backend computes."""
    gt = read_ground_truth(sim_dir)
    labels = sim_masks(sim_dir, [f.name for f in frames])
    for f in frames:
        if labels[f.name].shape != (f.height, f.width):
            raise BadInputError(Path(sim_dir) / f"masks_{f.name}.npz", f"mask is {labels[f.name].shape}, image is "
                                f"{(f.height, f.width)}", field="labels")
    plane = table_plane(gt)
    clouds = [camera_cloud(f) for f in frames]
    instances, skipped = [], []
    for obj in sorted(gt["objects"], key=lambda o: int(o["label"])):
        iid = int(obj["label"])
        pts, cols, eyes = [], [], []
        for f, c in zip(frames, clouds, strict=False):
            hit = labels[f.name].reshape(-1)[c.pixels] == iid
            pts.append(c.points[hit])
            cols.append(c.colors[hit])
            eyes.append(np.repeat(np.asarray(f.T_world_cam, float)[None, :3, 3], int(hit.sum()), axis=0))
        points = np.concatenate(pts)
        pixels = {f.name: int((labels[f.name] == iid).sum()) for f in frames}
        if len(points) < 4:
            skipped.append(f"{obj['name']}: not visible in any camera ({len(points)} pixels)")
            continue
        inst = describe(iid, points, np.concatenate(cols), np.concatenate(eyes), plane, pixels, params.voxel_size,
                        label=str(obj["name"]))
        if max(pixels.values()) < params.min_mask_pixels:
            inst.flagged = f"seen by at most {max(pixels.values())} pixels in any camera"
        instances.append(inst)
    visible = {i.id for i in instances}
    for cam in labels:
        labels[cam] = np.where(np.isin(labels[cam], list(visible)), labels[cam], 0).astype(np.int32)
    return SceneSegmentation(plane=plane, instances=instances, labels=labels, skipped=skipped)


def oracle_mesh(sim_dir: Path, masks: dict[str, np.ndarray]) -> ReconstructedMesh:
    """The simulator's mesh of the object that an instance mask covers."""
    gt = read_ground_truth(sim_dir)
    label = match_labels(masks, sim_masks(sim_dir, list(masks)))
    if label is None:
        raise BadInputError(Path(sim_dir), "the instance covers no simulated object (background)", field="masks")
    obj = gt_object(gt, label)
    if not obj.get("mesh"):
        raise BadInputError(Path(sim_dir) / "ground_truth.json", f"object {obj['name']!r} has no mesh", field="mesh")
    v, f = read_ply(Path(sim_dir) / obj["mesh"])
    import trimesh

    return ReconstructedMesh(vertices=v, faces=f, completion="none",
                             watertight=bool(trimesh.Trimesh(v, f, process=False).is_watertight), method="oracle")


SYMMETRY_FROM_SIM: dict[str, Symmetry] = {"z": "rotational", "none": "none"}


def symmetry_class(sim_symmetry: str) -> Symmetry:
    """The simulator's symmetry word ('z', 'z2', 'none' ...) as a canonicalize class."""
    return SYMMETRY_FROM_SIM.get(sim_symmetry, "bilateral")


def oracle_canonical_frame(sim_dir: Path, segment_dir: Path, instance_id: int) -> CanonicalFrame:
    """The simulator's canonical frame of the object an instance's masks cover."""
    gt = read_ground_truth(sim_dir)
    cams = [p.stem[len("masks_"):] for p in sorted(Path(segment_dir).glob("masks_*.npz"))]
    seg = {c: read_npz(Path(segment_dir) / f"masks_{c}.npz", "labels", ndim=2) == instance_id for c in cams}
    label = match_labels(seg, sim_masks(sim_dir, cams))
    if label is None:
        raise BadInputError(Path(segment_dir), f"instance {instance_id} covers no simulated object", field="labels")
    frame = gt_object(gt, label)["canonical_frame"]
    return CanonicalFrame(T_world_canon=np.asarray(frame["T_world_canonical"], float),
                          extents=np.asarray(frame["extents"], float), symmetry=symmetry_class(frame["symmetry"]),
                          asymmetry=0.0)
