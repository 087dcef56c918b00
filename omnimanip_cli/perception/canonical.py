"""Canonical object frame from a closed mesh and the support plane (paper 3.2, geometric stand-in).

z is the support-plane normal. In the plane, x is the direction of the object's strongest
asymmetry (a handle, a spout, a drawer front, a laptop's hinge side): along each principal axis the
side with more surface far from the centre wins. An object without a clear asymmetry gets its long
axis as x. The origin is the bottom centre: on the axis of revolution when the body is one (a cup
with a handle), else the centre of the footprint. Symmetry: rotational (a body of revolution with
no feature), bilateral (mirror-symmetric about the canonical xz plane) or none.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from omnimanip_cli.perception.errors import TooSparseError
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.symmetry import fit_rotational

Symmetry = Literal["rotational", "bilateral", "none"]
ASYMMETRY_MIN = 0.12  # relative imbalance below which an axis counts as symmetric
ELONGATED = 1.6  # long / short footprint side from which x is the long axis whatever the asymmetry


@dataclass
class CanonicalFrame:
    T_world_canon: np.ndarray
    extents: np.ndarray  # along canonical x, y, z
    symmetry: Symmetry
    asymmetry: float  # imbalance that chose +x (0 = none, x is then the long axis)


def side_imbalance(u: np.ndarray, center: float) -> float:
    """(far mass on + side - on - side) / total: second moments of the samples about ``center``."""
    d = u - center
    pos, neg = np.sum(d[d > 0] ** 2), np.sum(d[d < 0] ** 2)
    total = pos + neg
    return float((pos - neg) / total) if total > 0 else 0.0


def footprint_axes(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Long and short side directions of the footprint's minimum-area rectangle.

    (Covariance axes of surface samples are unreliable: the tall sides of a near-square box weigh
    more than its footprint.)
    """
    _, (w, h), angle = cv2.minAreaRect(xy.astype(np.float32))
    a = np.radians(angle)
    d1, d2 = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    return (d1, d2) if w >= h else (d2, -d1)


TOP_BAND = 0.008  # m below the highest point: what rises above a lid (a knob)
BAR_ELONGATION = 1.4  # long / short spread of that top part from which it is a bar


def _top_bar_axis(local: np.ndarray) -> np.ndarray | None:
    """The horizontal direction of an elongated part on top of a body of revolution (a jar lid's knob
    bar), or None: a round body gives its footprint no direction, its top part may."""
    top = local[local[:, 2] > local[:, 2].max() - TOP_BAND, :2]
    if len(top) < 20:
        return None
    values, vectors = np.linalg.eigh(np.cov((top - top.mean(axis=0)).T))
    if values[0] <= 0 or np.sqrt(values[1] / values[0]) < BAR_ELONGATION:
        return None
    return vectors[:, 1]


def canonical_frame(vertices: np.ndarray, faces: np.ndarray, plane: Plane, *, samples: int = 4000,
                    rotational_tolerance: float = 0.07, bilateral_tolerance: float = 0.02, seed: int = 0
                    ) -> CanonicalFrame:
    """T_world_canon, extents and symmetry class of a world-frame mesh standing on ``plane``."""
    if len(vertices) < 4 or len(faces) < 4:
        raise TooSparseError(f"mesh has {len(vertices)} vertices and {len(faces)} faces, too few for a frame")
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    pts, face_idx = trimesh.sample.sample_surface(mesh, samples, seed=seed)
    normals = mesh.face_normals[face_idx]
    T = plane.frame(pts.mean(axis=0))
    local = (pts - T[:3, 3]) @ T[:3, :3]
    n_local = normals @ T[:3, :3]
    fit = fit_rotational(local, n_local)
    e1, e2 = footprint_axes(local[:, :2])
    revolution = fit is not None and fit.spread <= rotational_tolerance
    if revolution:
        r = np.linalg.norm(local[:, :2] - fit.center, axis=1)
        feature = r > fit.radius_at(local[:, 2]) * (1.0 + rotational_tolerance) + 0.003
        revolution = feature.mean() <= 0.2  # a handle is a small part; a box's corners are not
    if revolution:
        center = fit.center
        r = np.linalg.norm(local[:, :2] - center, axis=1)
        feature = r > fit.radius_at(local[:, 2]) * (1.0 + rotational_tolerance) + 0.003
        dirs = local[feature, :2] - center
        dirs = dirs / np.maximum(np.linalg.norm(dirs, axis=1, keepdims=True), 1e-9)
        resultant = dirs.mean(axis=0) if feature.any() else np.zeros(2)
        # a handle or spout: a few samples off the body, all on one side of the axis
        if feature.mean() >= 0.004 and np.linalg.norm(resultant) >= 0.6:
            x2d = resultant / np.linalg.norm(resultant)
            imbalance = float(feature.mean())
        else:
            x2d, imbalance = _top_bar_axis(local), 0.0
            if x2d is None:
                x2d = e1
    else:
        lo, hi = local[:, :2].min(axis=0), local[:, :2].max(axis=0)
        scores = []
        for e in (e1, e2):
            u = local[:, :2] @ e
            scores.append(side_imbalance(u, 0.5 * (u.min() + u.max())))
        long_extent, short_extent = (np.ptp(local[:, :2] @ e) for e in (e1, e2))
        # an elongated object (pen, hammer, battery) keeps its long axis: across it, a few millimetres
        # of reconstruction noise would read as asymmetry
        k = 0 if long_extent >= ELONGATED * short_extent else int(np.argmax(np.abs(scores)))
        if abs(scores[k]) >= ASYMMETRY_MIN or k == 0 and long_extent >= ELONGATED * short_extent:
            x2d = (e1, e2)[k] * np.sign(scores[k])
            imbalance = abs(scores[k])
        else:
            x2d = e1 * (np.sign(scores[0]) or 1.0)
            imbalance = 0.0
        uv = np.stack([local[:, :2] @ e1, local[:, :2] @ e2], axis=1)
        mid = 0.5 * (uv.min(axis=0) + uv.max(axis=0))
        center = mid[0] * e1 + mid[1] * e2
        del lo, hi
    x2d = x2d / np.linalg.norm(x2d)
    y2d = np.array([-x2d[1], x2d[0]])
    R_local = np.eye(3)
    R_local[:2, 0], R_local[:2, 1] = x2d, y2d
    canon = (local - np.array([center[0], center[1], 0.0])) @ R_local
    extents = np.ptp(canon, axis=0)
    T_local_canon = np.eye(4)
    T_local_canon[:3, :3] = R_local
    T_local_canon[:2, 3] = center
    T_world_canon = T @ T_local_canon
    other, _ = trimesh.sample.sample_surface(mesh, samples, seed=seed + 1)
    other_canon = (other - T_world_canon[:3, 3]) @ T_world_canon[:3, :3]
    symmetry = classify_symmetry(canon, other_canon, revolution and imbalance == 0.0, bilateral_tolerance)
    if not np.all(np.isfinite(T_world_canon)) or not np.all(np.isfinite(extents)):
        raise TooSparseError("the canonical frame is not finite (degenerate mesh)")
    return CanonicalFrame(T_world_canon=T_world_canon, extents=extents, symmetry=symmetry, asymmetry=imbalance)


def classify_symmetry(canon: np.ndarray, other: np.ndarray, revolution_without_feature: bool,
                      tolerance: float) -> Symmetry:
    """Rotational, bilateral (the mirror y -> -y matches the shape) or none.

    ``other`` is a second, independent sample of the same surface: its distance to ``canon`` is the
    sampling noise the mirrored copy is compared against.
    """
    if revolution_without_feature:
        return "rotational"
    tree = cKDTree(canon)
    size = float(np.max(np.ptp(canon, axis=0))) or 1.0
    baseline = float(np.mean(tree.query(other)[0]))
    mirrored = float(np.mean(tree.query(other * np.array([1.0, -1.0, 1.0]))[0]))
    return "bilateral" if (mirrored - baseline) / size < tolerance else "none"
