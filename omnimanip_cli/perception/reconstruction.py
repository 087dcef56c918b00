"""Per-instance mesh from the fused partial cloud: symmetry completion, then a closed surface."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.completion import Completion, complete, support_fill
from omnimanip_cli.perception.config import CompletionMeshParams
from omnimanip_cli.perception.descriptors import view_oriented_normals
from omnimanip_cli.perception.errors import TooSparseError
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import voxel_downsample
from omnimanip_cli.perception.surface import closed_surface, surface_voxel


@dataclass
class ReconstructedMesh:
    vertices: np.ndarray  # world frame
    faces: np.ndarray
    completion: Completion
    watertight: bool
    method: str


def reconstruct(points: np.ndarray, viewpoints: np.ndarray, plane: Plane, frames: Sequence[CameraFrame],
                params: CompletionMeshParams, others: np.ndarray | None = None) -> ReconstructedMesh:
    """A closed world-frame mesh of one instance; TooSparseError when its cloud cannot carry one.
    ``others``: the other instances' points (world), under which no unseen foot is filled."""
    sub = voxel_downsample(points, params.voxel_size / 2.0)
    points, viewpoints = points[sub], viewpoints[sub]
    if len(points) < params.min_points:
        raise TooSparseError(f"{len(points)} points after downsampling, fewer than min_points={params.min_points}")
    T = plane.frame(points.mean(axis=0))
    local = (points - T[:3, 3]) @ T[:3, :3]
    normals = view_oriented_normals(points, viewpoints) @ T[:3, :3]
    cloud = complete(local, normals, T, frames, tolerance=params.symmetry_tolerance, voxel=params.voxel_size,
                     margin=params.free_space_margin, sweep_missing_is_free=params.sweep_missing_is_free)
    voxel = surface_voxel(local, params.voxel_size)
    cloud_local, method = cloud.local, "completion+isosurface"
    if params.support_fill:
        others_local = None if others is None or not len(others) else (others - T[:3, 3]) @ T[:3, :3]
        foot = support_fill(cloud_local, T, frames, voxel=voxel, margin=params.free_space_margin,
                            gap=params.support_gap, others_local=others_local)
        if len(foot):
            cloud_local, method = np.concatenate([cloud_local, foot]), "completion+support+isosurface"
    cloud_local = cloud_local[cloud_local[:, 2] > -params.voxel_size]  # nothing below the support plane
    v_local, faces = closed_surface(cloud_local, voxel, params.smoothing)
    if len(faces) == 0:
        raise TooSparseError("the surface reconstruction produced no triangles")
    vertices = v_local @ T[:3, :3].T + T[:3, 3]
    mesh = trimesh.Trimesh(vertices, faces, process=True)
    return ReconstructedMesh(vertices=np.asarray(mesh.vertices), faces=np.asarray(mesh.faces),
                             completion=cloud.completion, watertight=bool(mesh.is_watertight),
                             method=method)
