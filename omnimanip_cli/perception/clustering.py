"""Euclidean clustering of the points standing on the support plane.

DBSCAN with ``min_samples = 1`` is exactly the connected components of the eps-neighbourhood graph;
scipy's KD-tree and csgraph compute that directly and deterministically (open3d's DBSCAN is
multithreaded and labels in a run-dependent order).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


@dataclass
class Cluster:
    indices: np.ndarray  # indices into the clustered points


def cluster_labels(points: np.ndarray, eps: float) -> np.ndarray:
    """Component label per point of the graph linking points closer than ``eps`` (labels in no set order)."""
    n = len(points)
    if n == 0:
        return np.zeros(0, np.int64)
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def euclidean_clusters(points: np.ndarray, eps: float) -> list[Cluster]:
    """Connected components of points closer than ``eps``, largest first (ties by lowest index)."""
    if len(points) == 0:
        return []
    labels = cluster_labels(points, eps)
    order = np.argsort(labels, kind="stable")
    splits = np.flatnonzero(np.diff(labels[order])) + 1
    groups = [g for g in np.split(order, splits)]
    groups.sort(key=lambda g: (-len(g), int(g.min())))
    return [Cluster(indices=g) for g in groups]


def chroma(colors: np.ndarray) -> np.ndarray:
    """RGB normalised by its sum: shading changes brightness, hardly the chromaticity."""
    return colors / np.maximum(colors.sum(axis=1, keepdims=True), 1e-6)


def colour_components(points: np.ndarray, colors: np.ndarray, eps: float, max_step: float) -> np.ndarray:
    """Component label per point of the eps-graph restricted to edges between similar chromaticities."""
    n = len(points)
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    c = chroma(colors)
    if len(pairs):
        pairs = pairs[np.linalg.norm(c[pairs[:, 0]] - c[pairs[:, 1]], axis=1) <= max_step]
    graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _footprint_area(xy: np.ndarray) -> float:
    if len(xy) < 3:
        return 0.0
    import cv2

    hull = cv2.convexHull(xy.astype(np.float32))
    return float(cv2.contourArea(hull))


def _inside_footprint(point: np.ndarray, xy: np.ndarray) -> float:
    """Signed distance of ``point`` into the convex hull of ``xy`` (negative: outside), m."""
    import cv2

    hull = cv2.convexHull(xy.astype(np.float32))
    return float(cv2.pointPolygonTest(hull, (float(point[0]), float(point[1])), True))


def split_stacked(points: np.ndarray, colors: np.ndarray, heights: np.ndarray, xy: np.ndarray, eps: float,
                  min_points: int, *, max_step: float = 0.05, max_support_thickness: float = 0.025,
                  max_centre_outside: float = 0.02) -> list[np.ndarray]:
    """Split a cluster into an object and the flat support it stands on (a cup on a dish), else keep it.

    Touching objects form one Euclidean cluster. They are told apart only in the one case a tabletop
    scene makes common and unambiguous: a differently coloured, thin, wider support (dish, tray, mat)
    with an object rising well above it, standing on it: the object's centre over the support's footprint
    (at most ``max_centre_outside`` beyond it, a footprint seen in part). A lid on a jar or a cap on a button
    is not split, nor a panel rising beside a slab's edge (a laptop's screen behind its base: 6-8 cm out).
    """
    labels = colour_components(points, colors, eps, max_step)
    ids, counts = np.unique(labels, return_counts=True)
    big = ids[np.argsort(-counts)][: 4]
    big = [b for b in big if counts[ids == b][0] >= min_points]
    for support in big:
        s = labels == support
        s_top = float(np.percentile(heights[s], 95))
        if s_top > max_support_thickness:
            continue
        for upper in big:
            if upper == support:
                continue
            u = labels == upper
            rise = float(heights[u].max()) - s_top
            if (float(np.percentile(heights[u], 5)) >= s_top - 0.01 and rise >= 2.0 * s_top
                    and _footprint_area(xy[s]) >= 2.0 * _footprint_area(xy[u])
                    and _inside_footprint(xy[u].mean(axis=0), xy[s]) >= -max_centre_outside):
                core = np.flatnonzero(s | u)
                rest = np.flatnonzero(~(s | u))
                owner = u[core]
                if len(rest):  # small colour fragments join the nearer part
                    _, nearest = cKDTree(points[core]).query(points[rest])
                    owner = np.concatenate([owner, u[core][nearest]])
                    core = np.concatenate([core, rest])
                return [core[owner], core[~owner]]
    return [np.arange(len(points))]


def gap_hidden(pa: np.ndarray, tree_b: cKDTree, pb: np.ndarray, seen_free, *, max_gap: float,
               max_free_share: float = 0.15, pairs_per_gap: int = 24, samples: int = 6) -> bool:
    """Whether points ``pa`` come within ``max_gap`` of ``pb`` (``tree_b`` its KD-tree) with the space
    between their closest pairs seen through by no camera (at most ``max_free_share`` of its samples)."""
    if len(pa) > 300:
        pa = pa[np.random.default_rng(0).choice(len(pa), 300, replace=False)]
    d, j = tree_b.query(pa, distance_upper_bound=max_gap)
    hit = np.isfinite(d)
    if not hit.any():
        return False
    order = np.argsort(d[hit])[:pairs_per_gap]
    p0, p1 = pa[hit][order], pb[j[hit][order]]
    t = np.linspace(0.0, 1.0, samples + 2)[1:-1]
    between = (p0[:, None, :] + t[None, :, None] * (p1 - p0)[:, None, :]).reshape(-1, 3)
    return float(np.mean(seen_free(between))) <= max_free_share


def merge_through_unseen(points: np.ndarray, colors: np.ndarray, groups: list[np.ndarray],
                         seen_free, *, max_gap: float, max_chroma_step: float = 0.06,
                         max_free_share: float = 0.15, min_points: int = 8, pairs_per_gap: int = 24,
                         samples: int = 6, colour_gap: float = 0.0, colour_chroma_step: float = 0.22,
                         colour_free_share: float = 0.08) -> list[np.ndarray]:
    """Join clusters of one colour whose gap no camera saw through: one object seen in pieces; and clusters of
    different colour (chroma step up to ``colour_chroma_step``) through a narrower gap (``colour_gap``) that
    the cameras saw through still less (``colour_free_share``): a laptop's dark screen and its white base,
    whose hinge a level camera and a wrist camera behind the screen both miss.

    A level camera sees the front of a teapot and a steep camera its back; nobody sees the top in
    between. A box side seen at a grazing angle comes as one pixel column every few centimetres. The
    pieces are further apart than the clustering radius, but the space between them is hidden (behind
    a surface or outside every view), never seen empty. Two objects apart have a gap some camera saw
    through, or differ in colour. ``seen_free(world) -> bool array``: points some camera saw through.
    Groups are index arrays into ``points``; the result keeps the first group's order of appearance.
    """
    big = [k for k, g in enumerate(groups) if len(g) >= min_points]
    if len(big) < 2:
        return groups
    chromas = {k: chroma(colors[groups[k]]).mean(axis=0) for k in big}
    trees = {k: cKDTree(points[groups[k]]) for k in big}
    parent = list(range(len(groups)))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for ai, a in enumerate(big):
        for b in big[ai + 1:]:
            if root(a) == root(b):
                continue
            step = float(np.linalg.norm(chromas[a] - chromas[b]))
            if step <= max_chroma_step:
                gap, free = max_gap, max_free_share
            elif colour_gap > 0 and step <= colour_chroma_step:
                gap, free = colour_gap, colour_free_share
            else:
                continue
            small, other = (a, b) if len(groups[a]) <= len(groups[b]) else (b, a)
            if gap_hidden(points[groups[small]], trees[other], points[groups[other]], seen_free, max_gap=gap,
                          max_free_share=free, pairs_per_gap=pairs_per_gap, samples=samples):
                parent[root(b)] = root(a)
    merged: dict[int, list[np.ndarray]] = {}
    for k, g in enumerate(groups):
        merged.setdefault(root(k), []).append(g)
    return [np.concatenate(v) for v in merged.values()]


def _normals(points: np.ndarray, radius: float) -> np.ndarray:
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=20))
    return np.asarray(pcd.normals)


def upright_planes(points: np.ndarray, *, distance: float, min_length: float, up: np.ndarray | None = None,
                   max_planes: int = 4, iterations: int = 300, seed: int = 0) -> np.ndarray:
    """Points on large upright planes (a wall, a shelf's back, a board): RANSAC planes whose normal is
    within 20 deg of horizontal and whose inliers run at least ``min_length`` along them."""
    from omnimanip_cli.perception.ransac import ransac_plane

    up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float)
    on_plane = np.zeros(len(points), bool)
    rest = np.arange(len(points))
    for k in range(max_planes):
        if len(rest) < 50:
            break
        inl = ransac_plane(points[rest], distance, iterations, seed + k)
        if len(inl) < 50:
            break
        p = points[rest[inl]]
        n = np.linalg.svd(p - p.mean(axis=0), full_matrices=False)[2][2]
        along = np.cross(n, up)
        length = float(np.ptp(p @ along)) if np.linalg.norm(along) > 1e-6 else 0.0
        if abs(n @ up) < np.sin(np.radians(20.0)) and length >= min_length:
            on_plane[rest[inl]] = True
        rest = np.delete(rest, inl)
    return on_plane


def split_by_colour_and_normals(points: np.ndarray, colors: np.ndarray, eps: float, min_points: int,
                                max_extent: float, *, colour_step: float = 0.05, crease_deg: float = 50.0
                                ) -> list[np.ndarray]:
    """Split a cluster larger than ``max_extent`` (an object against a wall, a rim, a board): first into
    colour components, then, for a piece still too large, off the large upright planes in it, then at
    normal creases (edges between surfaces meeting at more than ``crease_deg``). Pieces within the limit
    are clustered again in space; a piece that no step brings within the limit comes back as it is (the
    caller skips it). Small fragments join the nearest piece they touch. Index arrays into ``points``."""

    def spatial(idx: np.ndarray) -> list[np.ndarray]:
        return [idx[c.indices] for c in euclidean_clusters(points[idx], eps)]

    def by_labels(idx: np.ndarray, labels: np.ndarray) -> list[np.ndarray]:
        return [idx[labels == k] for k in np.unique(labels)]

    def fits(idx: np.ndarray) -> bool:
        return float(np.max(points[idx].max(axis=0) - points[idx].min(axis=0))) <= max_extent

    all_idx = np.arange(len(points))
    pieces = [q for p in by_labels(all_idx, colour_components(points, colors, eps, colour_step)) for q in spatial(p)]
    out: list[np.ndarray] = []
    for piece in pieces:
        if len(piece) < min_points or fits(piece):
            out.append(piece)
            continue
        wall = upright_planes(points[piece], distance=0.006, min_length=max_extent)
        sub = [piece[wall]] if wall.any() else []
        sub += spatial(piece[~wall]) if (~wall).any() else []
        for s in sub:
            if len(s) >= min_points and not fits(s):
                n = _normals(points[s], 2 * eps)
                pairs = cKDTree(points[s]).query_pairs(eps, output_type="ndarray")
                if len(pairs):
                    cos = np.abs(np.einsum("ij,ij->i", n[pairs[:, 0]], n[pairs[:, 1]]))
                    pairs = pairs[cos >= np.cos(np.radians(crease_deg))]
                graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(len(s), len(s)))
                out += by_labels(s, connected_components(graph, directed=False)[1])
            else:
                out.append(s)
    big = [p for p in out if len(p) >= min_points]
    small = [p for p in out if len(p) < min_points]
    if not big:
        return [all_idx]
    if small:  # fragments (shading, a crease line) join the big piece they touch, else are left out
        trees = [cKDTree(points[b]) for b in big]
        for frag in small:
            d = [float(t.query(points[frag], distance_upper_bound=eps)[0].min()) for t in trees]
            k = int(np.argmin(d))
            if np.isfinite(d[k]):
                big[k] = np.concatenate([big[k], frag])
    return big
