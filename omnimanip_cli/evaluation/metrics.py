"""Perception metrics against ground truth: mask IoU, one-to-one matching, Chamfer distance, axis,
rotation and centre errors, the symmetry class of a ground-truth mesh, medians and p90s."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation


def mask_iou(pred: dict[str, np.ndarray], truth: dict[str, np.ndarray]) -> float:
    """IoU of two boolean masks pooled over every camera (intersections and unions summed)."""
    inter = sum(int((pred[c] & truth[c]).sum()) for c in truth if c in pred)
    union = sum(int((pred.get(c, np.zeros_like(truth[c])) | truth[c]).sum()) for c in truth)
    return inter / union if union else 0.0


def iou_matrix(instance_labels: dict[str, np.ndarray], truth: dict[str, np.ndarray], gt_labels: Sequence[int],
               instance_ids: Sequence[int]) -> np.ndarray:
    """Pooled-over-cameras IoU of every ground-truth object (rows) with every instance (columns)."""
    inter = np.zeros((len(gt_labels), len(instance_ids)))
    area_t, area_p = np.zeros(len(gt_labels)), np.zeros(len(instance_ids))
    gi = {g: i for i, g in enumerate(gt_labels)}
    pi = {p: j for j, p in enumerate(instance_ids)}
    for cam, t in truth.items():
        p = instance_labels.get(cam, np.zeros_like(t))
        for g, n in zip(*np.unique(t, return_counts=True), strict=True):
            if int(g) in gi:
                area_t[gi[int(g)]] += n
        for q, n in zip(*np.unique(p, return_counts=True), strict=True):
            if int(q) in pi:
                area_p[pi[int(q)]] += n
        both = (t > 0) & (p > 0)
        pairs, counts = np.unique(np.stack([t[both], p[both]]), axis=1, return_counts=True)
        for (g, q), n in zip(pairs.T.tolist(), counts.tolist(), strict=True):
            if g in gi and q in pi:
                inter[gi[g], pi[q]] += n
    union = area_t[:, None] + area_p[None, :] - inter
    return np.where(union > 0, inter / np.maximum(union, 1), 0.0)


def match_one_to_one(instance_labels: dict[str, np.ndarray], truth: dict[str, np.ndarray],
                     gt_labels: Sequence[int], instance_ids: Sequence[int]) -> dict[int, tuple[int, float]]:
    """Ground-truth label -> (instance id, IoU) by Hungarian assignment on IoU; pairs that do not
    overlap at all are no match. Every instance serves at most one object."""
    if not gt_labels or not instance_ids:
        return {}
    iou = iou_matrix(instance_labels, truth, gt_labels, instance_ids)
    rows, cols = linear_sum_assignment(-iou)
    return {int(gt_labels[r]): (int(instance_ids[c]), float(iou[r, c])) for r, c in zip(rows, cols, strict=True)
            if iou[r, c] > 0}


def chamfer_cm(a: trimesh.Trimesh, b: trimesh.Trimesh, samples: int = 5000, seed: int = 0) -> float:
    """Symmetric mean nearest-neighbour distance between the two surfaces, centimetres."""
    pa, _ = trimesh.sample.sample_surface(a, samples, seed=seed)
    pb, _ = trimesh.sample.sample_surface(b, samples, seed=seed + 1)
    d_ab = cKDTree(pb).query(pa)[0].mean()
    d_ba = cKDTree(pa).query(pb)[0].mean()
    return float(50.0 * (d_ab + d_ba))


def angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    u, v = np.asarray(u, float), np.asarray(v, float)
    c = float(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def axis_error_deg(x_pred: np.ndarray, x_true: np.ndarray, up: np.ndarray, symmetry: str,
                   directed: bool = False) -> float:
    """Angle between the in-plane x axes modulo the ground-truth symmetry.

    ``symmetry`` uses the simulator's words: 'z' (any turn about up: x is undefined, error 0),
    'zN' (N-fold: modulo 360/N degrees), anything else: the full angle. Undirected (the default)
    compares the axes as lines (0..90 deg); ``directed`` also counts a flipped +x (0..180 deg).
    """
    up = np.asarray(up, float) / np.linalg.norm(up)

    def flat(v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, float) - up * (np.asarray(v, float) @ up)
        return v / max(np.linalg.norm(v), 1e-12)

    if symmetry == "z":
        return 0.0
    a = angle_deg(flat(x_pred), flat(x_true))
    if symmetry.startswith("z") and symmetry[1:].isdigit():
        period = 360.0 / int(symmetry[1:])
        a = a % period
        a = min(a, period - a)
    return a if directed else min(a, 180.0 - a)


def rotation_error_deg(R_pred: np.ndarray, R_true: np.ndarray, symmetry: str) -> float:
    """Geodesic angle between two canonical frames modulo the ground truth's symmetry about its z.

    'z' (any turn about z): the angle between the z axes; 'zN': the smallest angle over the N turns
    about z; anything else: the full angle (0..180 deg).
    """
    A, B = np.asarray(R_pred, float)[:3, :3], np.asarray(R_true, float)[:3, :3]
    if symmetry == "z":
        return angle_deg(A[:, 2], B[:, 2])
    turns = int(symmetry[1:]) if symmetry.startswith("z") and symmetry[1:].isdigit() else 1
    best = 180.0
    for k in range(turns):
        Rz = Rotation.from_euler("z", 2.0 * np.pi * k / turns).as_matrix()
        best = min(best, float(np.degrees(Rotation.from_matrix((B @ Rz).T @ A).magnitude())))
    return best


def mirror_symmetric(mesh_canonical: trimesh.Trimesh, tolerance: float = 0.005, samples: int = 4000) -> bool:
    """Whether a mesh (in its canonical frame) matches its mirror image y -> -y: the mean distance of
    the mirrored surface exceeds that of a second sample by less than ``tolerance`` x its size."""
    a, _ = trimesh.sample.sample_surface(mesh_canonical, samples, seed=0)
    b, _ = trimesh.sample.sample_surface(mesh_canonical, samples, seed=1)
    tree = cKDTree(a)
    size = float(np.max(np.ptp(a, axis=0))) or 1.0
    return (float(tree.query(b * [1.0, -1.0, 1.0])[0].mean()) - float(tree.query(b)[0].mean())) / size < tolerance


def true_symmetry_class(sim_symmetry: str, mesh_canonical: trimesh.Trimesh | None) -> str | None:
    """The canonicalize class (rotational, bilateral, none) of a ground-truth object: rotational when
    the simulator says any turn about z; else bilateral when its mesh is mirror symmetric."""
    if sim_symmetry == "z":
        return "rotational"
    if mesh_canonical is None:
        return None
    return "bilateral" if mirror_symmetric(mesh_canonical) else "none"


def obb_center(T_world_canon: np.ndarray, vertices_world: np.ndarray) -> np.ndarray:
    """World centre of the box bounding ``vertices`` along the axes of ``T_world_canon``."""
    T = np.asarray(T_world_canon, float)
    local = (vertices_world - T[:3, 3]) @ T[:3, :3]
    mid = 0.5 * (local.min(axis=0) + local.max(axis=0))
    return T[:3, :3] @ mid + T[:3, 3]


def _finite(values: Sequence[float | None]) -> list[float]:
    return [float(v) for v in values if v is not None and np.isfinite(v)]


def median(values: Sequence[float | None]) -> float | None:
    vals = _finite(values)
    return float(np.median(vals)) if vals else None


def p90(values: Sequence[float | None], higher_is_better: bool = False) -> float | None:
    """The value 90 percent of the records do at least as well as: the 90th percentile of an error,
    the 10th percentile of a score such as IoU."""
    vals = _finite(values)
    return float(np.percentile(vals, 10 if higher_is_better else 90)) if vals else None
