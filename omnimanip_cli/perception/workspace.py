"""The workspace of a scene in any world frame: the space above the support plane's region, less what
stands beyond its seen edge and the structures that span that edge (walls, rims, a robot's pedestal).

An object on a table stands on the table: its footprint lies inside the region the plane's inliers
cover. What stands where the cameras saw the plane end (a pedestal beside the table, the top of a
wall along its border) is no object on it, and a structure that reaches from there across the border
(a wall's inner face, a tray's rim) is removed with it, so that an object standing against it is no
longer one cluster with it. A border the cameras did not see beyond (the view ends on the table, an
object hides it) removes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.perception.clustering import euclidean_clusters
from omnimanip_cli.perception.plane import SupportRegion


@dataclass
class Workspace:
    candidate: np.ndarray  # bool per point: above the plane, in the workspace, not a border structure
    skipped: list[str] = field(default_factory=list)


def in_box(points: np.ndarray, lo: list[float] | None, hi: list[float] | None) -> np.ndarray:
    inside = np.ones(len(points), bool)
    if lo is not None:
        inside &= np.all(points >= np.asarray(lo), axis=1)
    if hi is not None:
        inside &= np.all(points <= np.asarray(hi), axis=1)
    return inside


def border_structures(points: np.ndarray, above: np.ndarray, region: SupportRegion, *, margin: float,
                      band: float, absent_reach: float, max_extent: float, eps: float, min_points: int,
                      beyond_share: float = 0.3, piece_gap: float = 0.07) -> Workspace:
    """Points of ``above`` that stand on the region, less what stands beyond its seen edge and the
    structures reaching from there into a ``band`` along the border (their part inside the band).

    A point is beyond the edge when its footprint lies more than ``margin`` outside the region and
    within ``absent_reach`` of where a camera saw the plane absent; a structure goes when at least
    ``beyond_share`` of it is beyond (a few noisy readings past an occluded border are not). One that
    runs along the border longer than ``max_extent`` (a wall, a rim: no object is that large) goes too,
    wherever the cameras saw beyond it or not. Every removed structure of at least ``min_points``
    points is listed with its place and size.
    """
    inside = region.signed_distance(points)
    beyond = above & (inside < -margin) & (region.distance_to_absent(points) < absent_reach)
    near = above & ~beyond & (inside < band)
    idx = np.flatnonzero(beyond | near)
    removed = beyond.copy()
    skipped: list[str] = []
    hugging: list[np.ndarray] = []  # components lying along the border, kept for now
    structure = np.zeros(len(points), bool)  # the removed structures (not stray readings beyond the edge)
    for c in euclidean_clusters(points[idx], eps):
        members = idx[c.indices]
        out = beyond[members]
        p = points[members]
        long = float(np.max(p.max(axis=0) - p.min(axis=0))) > max_extent
        if out.sum() < beyond_share * len(members) and not long:
            hugging.append(members)  # along the border, hardly beyond it: an object at the table's edge, or
            continue                 # a piece of a wall seen apart from the rest (decided below)
        removed[members] = True
        structure[members] = True
        if len(members) >= min_points:
            size = np.round(p.max(axis=0) - p.min(axis=0), 2).tolist()
            skipped.append(f"structure of {len(members)} points at {np.round(p.mean(axis=0), 3).tolist()}, "
                           f"{size} m: {int(out.sum())} points beyond the support plane's seen edge, "
                           f"{int((~out).sum())} along its border (wall, rim, robot base or background)")
    # a piece that lies wholly along the border next to a removed structure is more of that wall or rim
    walls = points[structure & (inside > -4 * band)]
    if len(walls):
        from scipy.spatial import cKDTree

        tree = cKDTree(walls)
        for members in hugging:
            whole = float(np.mean(inside[members] < band)) >= 0.8
            if whole and np.isfinite(tree.query(points[members], distance_upper_bound=piece_gap)[0]).any():
                removed[members] = True
                if len(members) >= min_points:
                    p = points[members]
                    skipped.append(f"structure of {len(members)} points at {np.round(p.mean(axis=0), 3).tolist()}: "
                                   "lies along the support plane's border next to a removed wall or rim")
    return Workspace(candidate=above & ~removed, skipped=skipped)
