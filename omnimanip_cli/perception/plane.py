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


@dataclass
class SupportRegion:
    """Where the support plane is: the convex hull of its largest patch of inliers, on a grid in plane
    coordinates, and where cameras saw that the plane does not reach (seen through it: a table's edge).

    The workspace of a scene in any world frame: objects stand inside the region; what stands beyond a
    seen edge (a robot pedestal beside the table, a wall along its border) is no object on it.
    """

    frame: np.ndarray  # world-from-plane transform (Plane.frame)
    origin: np.ndarray  # plane xy of grid cell (0, 0)'s corner
    cell: float
    inside_distance: np.ndarray  # (H, W) m: > 0 inside the region (distance to its boundary), < 0 outside
    absent_distance: np.ndarray  # (H, W) m: distance to the nearest cell where the plane was seen absent
    area: float  # m^2 of the region

    def _cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xy = (np.asarray(points, float) - self.frame[:3, 3]) @ self.frame[:3, :2]
        ij = np.floor((xy - self.origin) / self.cell).astype(np.int64)
        h, w = self.inside_distance.shape
        return np.clip(ij[:, 0], 0, h - 1), np.clip(ij[:, 1], 0, w - 1)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Per point: distance of its footprint inside the region's boundary (negative outside), m."""
        i, j = self._cells(points)
        return self.inside_distance[i, j]

    def distance_to_absent(self, points: np.ndarray) -> np.ndarray:
        """Per point: distance of its footprint to where the plane was seen not to be, m (inf: nowhere)."""
        i, j = self._cells(points)
        return self.absent_distance[i, j]


def _facing_up(points: np.ndarray, inliers: np.ndarray, near: np.ndarray, up: np.ndarray,
               radius: float = 0.03, min_cos: float = 0.8) -> np.ndarray:
    """Which inliers lie on a surface facing up: an upright surface (a pedestal, a wall's foot) crossing the
    plane's slab has inliers too, on its side. Normals from the points near the slab (open3d, local PCA)."""
    import open3d as o3d

    idx = np.flatnonzero(near)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points[idx]))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=40))
    cos = np.abs(np.asarray(pcd.normals) @ up)
    facing = np.zeros(len(points), bool)
    facing[idx] = cos >= min_cos
    return facing[inliers]


def support_region(plane: Plane, points: np.ndarray, *, distance: float, seen_through, cell: float = 0.01,
                   close_cells: int = 5, open_cells: int = 5, min_share: float = 0.2, pad: float = 0.6,
                   below: float = 0.05) -> SupportRegion:
    """The region of ``plane`` its inliers among ``points`` cover (see :class:`SupportRegion`).

    The inlier cells are closed over ``close_cells`` (sparse rows of a grazing view join up) and opened
    over ``open_cells`` (lines of inliers where an upright surface crosses the plane go); patches
    of at least ``min_share`` of the largest one count (a table seen in two pieces behind an object),
    and the region is their convex hull: what stands on the table hides it, and a hull does not care.
    ``seen_through(world) -> bool``: world points some camera saw through (free space); a cell centre
    seen through at the plane's height, or one over points seen ``below`` the plane, is where the plane is
    absent (beyond the table's edge); isolated such cells (sensor noise) are dropped.
    """
    import cv2

    T = plane.frame()
    xy = (np.asarray(points, float) - T[:3, 3]) @ T[:3, :2]
    h = plane.height(points)
    inl = np.abs(h) < distance
    inl[inl] = _facing_up(points, inl, np.abs(h) < 4 * distance, plane.normal)
    if not inl.any():
        raise NoSupportPlaneError("support plane has no inliers to bound it")
    level = xy[h > -distance]  # the grid spans the plane and what stands on it, not the floor far below
    origin = level.min(axis=0) - pad
    shape = tuple((np.floor((level.max(axis=0) + pad - origin) / cell) + 1).astype(int))
    xy = np.clip(xy, origin, origin + (np.asarray(shape) - 1) * cell)
    ij = np.floor((xy[inl] - origin) / cell).astype(np.int64)
    occ = np.zeros(shape, np.uint8)
    occ[ij[:, 0], ij[:, 1]] = 1
    occ = cv2.morphologyEx(occ, cv2.MORPH_CLOSE, np.ones((close_cells, close_cells), np.uint8))
    # a vertical surface crossing the plane's slab (a pedestal, a wall's foot) leaves a line of inliers,
    # not an area: opening drops lines
    occ = cv2.morphologyEx(occ, cv2.MORPH_OPEN, np.ones((open_cells, open_cells), np.uint8))
    if not occ.any():
        raise NoSupportPlaneError("support plane inliers form no area (only lines)")
    n, lab, stats, _ = cv2.connectedComponentsWithStats(occ, connectivity=8)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = 1 + np.flatnonzero(areas >= min_share * areas.max())
    cells = np.argwhere(np.isin(lab, keep))
    hull = cv2.convexHull(cells[:, ::-1].astype(np.int32))  # (x=col, y=row) for OpenCV
    region = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(region, hull, 1)
    inside = cv2.distanceTransform(region, cv2.DIST_L2, 5) * cell
    outside = cv2.distanceTransform(1 - region, cv2.DIST_L2, 5) * cell
    centres = origin + (np.indices(shape).reshape(2, -1).T + 0.5) * cell
    world = T[:3, 3] + centres @ T[:3, :2].T - 0.002 * plane.normal  # just below the surface: a table hides it
    absent = np.asarray(seen_through(world), bool).reshape(shape)
    below = h < -below
    if below.any():  # seen under the plane's height there: the floor, a pedestal's foot, the table's side
        bij = np.floor((xy[below] - origin) / cell).astype(np.int64)
        absent[bij[:, 0], bij[:, 1]] = True
    # isolated cells are sensor noise (a reading behind the table at a grazing angle), not an edge seen
    absent = cv2.morphologyEx(absent.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)).astype(bool)
    absent &= region == 0
    if absent.any():
        to_absent = cv2.distanceTransform((~absent).astype(np.uint8), cv2.DIST_L2, 5) * cell
    else:
        to_absent = np.full(shape, np.inf, np.float32)
    return SupportRegion(frame=T, origin=origin, cell=cell, inside_distance=np.where(region > 0, inside, -outside),
                         absent_distance=to_absent, area=float(region.sum()) * cell * cell)
