"""A closed surface around a completed object cloud: occupancy volume, filled, iso-surfaced (open3d).

The cloud marks voxels; a closing (dilate, fill, erode) joins the samples into one shell, the
footprint on the support plane closes the bottom, enclosed space is filled (a box becomes solid;
a cup stays open at the top), and open3d's flying-edges iso-surface of the smoothed volume is
closed by construction because the volume is padded with empty space.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

PAD = 3
MAX_HIDDEN_FOOT = 0.03  # m: a gap this small between the plane and the lowest seen point is filled
ISO_LEVEL = 0.35  # below 0.5: a one-voxel sheet smoothed by sigma 0.8 peaks near 0.45 and must survive


def occupancy(local: np.ndarray, voxel: float) -> tuple[np.ndarray, np.ndarray]:
    """(bool grid [x, y, z], world-of-index origin) with PAD empty voxels on every side."""
    lo = local.min(axis=0) - PAD * voxel
    idx = np.floor((local - lo) / voxel).astype(np.int64)
    shape = idx.max(axis=0) + PAD + 1
    grid = np.zeros(shape, bool)
    grid[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    return grid, lo


def convex_footprint(mask: np.ndarray) -> np.ndarray:
    """The convex hull of a 2-D mask, filled (the outline of a box's foot seen from two sides closes)."""
    import cv2

    xs, ys = np.nonzero(mask)
    out = np.zeros(mask.shape, np.uint8)
    if len(xs) >= 3:
        hull = cv2.convexHull(np.column_stack([ys, xs]).astype(np.int32))
        cv2.fillConvexPoly(out, hull, 1)
    return out.astype(bool) | mask


def solidify(grid: np.ndarray, lo: np.ndarray, voxel: float, base_height: float = 0.01) -> np.ndarray:
    """Dilation, a bottom cap from the footprint of the lowest ``base_height``, hole filling.

    A shape that closes (a box seen from three sides and mirrored) is filled; the erosion undoes the
    dilation, leaving walls seen from one side one voxel thick (the iso-level keeps those).
    """
    ball = ndimage.generate_binary_structure(3, 1)
    g = ndimage.binary_dilation(grid, ball)
    z0 = int(np.clip(np.floor(-lo[2] / voxel), 0, g.shape[2] - 1))  # index of the support plane (local z = 0)
    occupied_z = np.flatnonzero(g.any(axis=(0, 1)))
    if len(occupied_z):
        start = max(z0, int(occupied_z[0]))
        stop = start + max(1, int(round(base_height / voxel)))
        footprint = convex_footprint(g[:, :, start:stop].any(axis=2))
        # the object stands on the plane: its unseen foot (hidden by the table's grazing view) reaches down
        floor = z0 if (start - z0) * voxel <= MAX_HIDDEN_FOOT else start
        g[:, :, floor:start + 2] |= footprint[:, :, None]
    filled = ndimage.binary_fill_holes(g)
    return ndimage.binary_erosion(filled, ball, border_value=0) | grid


def surface_voxel(local: np.ndarray, voxel: float, max_cells: int = 100) -> float:
    """The voxel size for a cloud: at least ``voxel``, coarse enough that neighbouring samples touch
    (1.2 x the median spacing) and that the grid stays under ``max_cells`` along its longest side."""
    from scipy.spatial import cKDTree

    sub = local[:: max(1, len(local) // 3000)]
    spacing = float(np.median(cKDTree(local).query(sub, k=2)[0][:, 1])) if len(local) > 1 else voxel
    extent = float(np.max(np.ptp(local, axis=0))) if len(local) else 0.0
    return max(voxel, 1.2 * spacing, extent / max_cells)


def closed_surface(local: np.ndarray, voxel: float, smoothing: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3) local frame, faces (M, 3)) of the iso-surface around the solidified occupancy."""
    import open3d as o3d

    grid, lo = occupancy(local, voxel)
    solid = solidify(grid, lo, voxel).astype(np.float32)
    if smoothing > 0:
        solid = ndimage.gaussian_filter(solid, smoothing)
    # open3d indexes the volume [z, y, x] and puts the voxel centre [k, j, i] at (i, j, k)
    volume = o3d.core.Tensor(np.ascontiguousarray(solid.transpose(2, 1, 0)))
    mesh = o3d.t.geometry.TriangleMesh.create_isosurfaces(volume, [ISO_LEVEL])
    v = mesh.vertex.positions.numpy().astype(np.float64)
    f = mesh.triangle.indices.numpy().astype(np.int64)
    return (v + 0.5) * voxel + lo, f
