"""Perception metrics against ground truth: mask IoU, Chamfer distance, axis and centre errors."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree


def mask_iou(pred: dict[str, np.ndarray], truth: dict[str, np.ndarray]) -> float:
    """IoU of two boolean masks pooled over every camera (intersections and unions summed)."""
    inter = sum(int((pred[c] & truth[c]).sum()) for c in truth if c in pred)
    union = sum(int((pred.get(c, np.zeros_like(truth[c])) | truth[c]).sum()) for c in truth)
    return inter / union if union else 0.0


def best_instance(instance_labels: dict[str, np.ndarray], truth: dict[str, np.ndarray], gt_label: int) -> int | None:
    """The predicted instance id overlapping ground-truth object ``gt_label`` the most, over all cameras."""
    votes: dict[int, int] = {}
    for cam, t in truth.items():
        if cam not in instance_labels:
            continue
        values, counts = np.unique(instance_labels[cam][t == gt_label], return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist(), strict=False):
            if v:
                votes[v] = votes.get(v, 0) + c
    return max(votes, key=lambda k: (votes[k], -k)) if votes else None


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


def obb_center(T_world_canon: np.ndarray, vertices_world: np.ndarray) -> np.ndarray:
    """World centre of the box bounding ``vertices`` along the axes of ``T_world_canon``."""
    T = np.asarray(T_world_canon, float)
    local = (vertices_world - T[:3, 3]) @ T[:3, :3]
    mid = 0.5 * (local.min(axis=0) + local.max(axis=0))
    return T[:3, :3] @ mid + T[:3, 3]


def median(values: list[float | None]) -> float | None:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.median(vals)) if vals else None
