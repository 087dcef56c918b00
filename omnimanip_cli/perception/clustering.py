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


def euclidean_clusters(points: np.ndarray, eps: float) -> list[Cluster]:
    """Connected components of points closer than ``eps``, largest first (ties by lowest index)."""
    n = len(points)
    if n == 0:
        return []
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    order = np.argsort(labels, kind="stable")
    splits = np.flatnonzero(np.diff(labels[order])) + 1
    groups = [g for g in np.split(order, splits)]
    groups.sort(key=lambda g: (-len(g), int(g.min())))
    return [Cluster(indices=g) for g in groups]
