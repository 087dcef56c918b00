"""The support plane under the objects: RANSAC (open3d) constrained to be roughly horizontal."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.perception.errors import NoSupportPlaneError
from omnimanip_cli.perception.ransac import ransac_plane


@dataclass
class Plane:
    """n . x + offset = 0 with the unit normal pointing up (towards the objects)."""

    normal: np.ndarray
    offset: float
    inliers: int

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of each point above the plane."""
        return points @ self.normal + self.offset

    def frame(self, origin_xy: np.ndarray | None = None) -> np.ndarray:
        """A world-from-plane transform: z along the normal, origin on the plane (near ``origin_xy``)."""
        z = self.normal
        ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = ref - z * (ref @ z)
        x /= np.linalg.norm(x)
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
        p = np.zeros(3) if origin_xy is None else np.asarray(origin_xy, float)
        T[:3, 3] = p - z * (p @ z + self.offset)
        return T


def _refit(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane through inliers (smallest singular vector)."""
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c, full_matrices=False)
    n = vt[2]
    return n, float(-n @ c)


def fit_support_plane(points: np.ndarray, *, distance: float, iterations: int = 400,
                      up_prior: np.ndarray | None = None, up_tolerance_deg: float = 30.0,
                      min_inliers: int = 200, attempts: int = 4, seed: int = 0) -> Plane:
    """The largest plane whose normal is within ``up_tolerance_deg`` of ``up_prior`` (any when None).

    Planes with another orientation (walls, box sides) are removed and the search repeated.
    """
    remaining = np.asarray(points, float)
    prior = None if up_prior is None else np.asarray(up_prior, float) / np.linalg.norm(up_prior)
    cos_tol = np.cos(np.radians(up_tolerance_deg))
    for _ in range(attempts):
        if len(remaining) < max(min_inliers, 3):
            break
        idx = ransac_plane(remaining, distance, iterations, seed)
        if len(idx) < min_inliers:
            break
        n, d = _refit(remaining[idx])
        if prior is not None and n @ prior < 0:
            n, d = -n, -d
        if prior is None or n @ prior >= cos_tol:
            if prior is None and n[2] < 0:  # no prior: keep the convention that up has positive z
                n, d = -n, -d
            inl = int(np.sum(np.abs(points @ n + d) < distance))
            return Plane(normal=n, offset=d, inliers=inl)
        remaining = np.delete(remaining, idx, axis=0)
    raise NoSupportPlaneError(
        f"no support plane: no plane of at least {min_inliers} points within {up_tolerance_deg:.0f} deg of "
        f"up {None if prior is None else prior.round(3).tolist()}")
