"""Rotational symmetry about the up axis, measured on a partial cloud in a gravity-aligned frame.

Points are in a local frame whose z is the support-plane normal. For a surface of revolution the
outermost radius in every direction of a height slice is the same; for a box it swings between
the half side and the half diagonal. The spread of the per-direction outer radius (interquartile
range over the median, robust to a handle or a spout covering a few directions) decides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ANGLE_BINS = 36


@dataclass
class RotationalFit:
    center: np.ndarray  # (2,) axis position in the local xy plane
    spread: float  # 75th percentile over slices of IQR / median of the outer radius per direction
    slice_edges: np.ndarray  # (S + 1,) heights
    slice_radius: np.ndarray  # (S,) outer radius per slice (nan where unseen)

    def radius_at(self, z: np.ndarray) -> np.ndarray:
        idx = np.clip(np.searchsorted(self.slice_edges, z) - 1, 0, len(self.slice_radius) - 1)
        return self.slice_radius[idx]


def _circle(xy: np.ndarray, start: np.ndarray, f_scale: float = 0.002, iterations: int = 10) -> np.ndarray:
    """Centre of the circle through ``xy``: geometric least squares by reweighted Gauss-Newton.

    Soft-L1 weights (scale ``f_scale``) keep a handle's points from pulling the centre; the solve is
    a 3x3 system per iteration, cheap enough to run per slice.
    """
    c = np.asarray(start, float).copy()
    r = float(np.median(np.linalg.norm(xy - c, axis=1)))
    for _ in range(iterations):
        d = np.maximum(np.linalg.norm(xy - c, axis=1), 1e-9)
        res = d - r
        w = 1.0 / np.sqrt(1.0 + (res / f_scale) ** 2)
        J = np.column_stack([-(xy - c) / d[:, None], -np.ones(len(xy))])
        JW = J * w[:, None]
        step = np.linalg.lstsq(JW.T @ J + 1e-12 * np.eye(3), -JW.T @ res, rcond=None)[0]
        c += step[:2]
        r += step[2]
        if np.linalg.norm(step) < 1e-6:
            break
    return c


def _outer_points(xy: np.ndarray, center: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(outer radius per occupied angle bin, the point giving it) of one slice."""
    d = xy - center
    r = np.linalg.norm(d, axis=1)
    a = ((np.arctan2(d[:, 1], d[:, 0]) + np.pi) / (2 * np.pi) * ANGLE_BINS).astype(int) % ANGLE_BINS
    order = np.lexsort((-r, a))
    first = order[np.r_[True, np.diff(a[order]) != 0]]
    return r[first], xy[first]


def outward_facing(local: np.ndarray, normals: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Points whose visible side faces away from the vertical axis at ``center`` (outer walls, tops).

    The inner wall of a cup, seen through its opening, faces the axis and would pull an outer-radius
    fit inwards.
    """
    radial = local[:, :2] - center
    n_h = normals[:, :2]
    return np.einsum("ij,ij->i", radial, n_h) >= -0.3 * np.linalg.norm(radial, axis=1) * np.linalg.norm(n_h, axis=1)


def fit_rotational(local: np.ndarray, normals: np.ndarray | None = None, slice_height: float = 0.01,
                   min_slice_points: int = 12) -> RotationalFit | None:
    """The vertical axis and outer-radius profile of ``local`` points, or None when too few slices.

    ``normals`` (local frame, facing the camera that saw each point) let the fit ignore inner walls.
    """
    if normals is not None:
        first = fit_rotational(local, None, slice_height, min_slice_points)
        if first is None:
            return None
        keep = outward_facing(local, normals, first.center)
        if keep.sum() < min_slice_points:
            return first
        local = local[keep]
    z = local[:, 2]
    top = float(z.max())
    n_slices = max(1, int(np.ceil(top / slice_height)))
    edges = np.linspace(min(0.0, float(z.min())), top + 1e-9, n_slices + 1)
    slices = [np.flatnonzero((z >= lo) & (z < hi)) for lo, hi in zip(edges[:-1], edges[1:], strict=False)]
    usable = [s for s in slices if len(s) >= min_slice_points]
    if not usable:
        return None
    center = np.median(local[:, :2], axis=0)
    for _ in range(2):  # all points, then the outermost point of each direction
        centers = []
        for s in usable:
            xy = local[s, :2] if _ == 0 else _outer_points(local[s, :2], center)[1]
            if len(xy) >= 5:
                centers.append(_circle(xy, center))
        if not centers:
            return None
        center = np.median(np.asarray(centers), axis=0)
    spreads, radius = [], np.full(n_slices, np.nan)
    for i, s in enumerate(slices):
        if len(s) < min_slice_points:
            continue
        r_outer, _ = _outer_points(local[s, :2], center)
        med = float(np.median(r_outer))
        radius[i] = med
        if len(r_outer) >= 8 and med > 1e-4:
            q1, q3 = np.percentile(r_outer, [25, 75])
            spreads.append((q3 - q1) / med)
    if not spreads:
        return None
    filled = np.where(np.isnan(radius), np.nanmedian(radius), radius)
    return RotationalFit(center=center, spread=float(np.percentile(spreads, 75)), slice_edges=edges,
                         slice_radius=filled)
