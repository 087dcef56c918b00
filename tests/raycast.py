"""Depth images of triangle meshes on a table, ray-cast exactly (open3d), for tracker and executor tests."""

from __future__ import annotations

import numpy as np
import open3d as o3d
import trimesh

from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.geometry.camera import intrinsics, look_at

WIDTH, HEIGHT = 320, 240


def render(instruction: str, meshes: list[tuple[trimesh.Trimesh, np.ndarray]], eyes: list[np.ndarray]) -> Observation:
    """Depth of every camera looking at the workspace, a table plane z=0 included."""
    scene = o3d.t.geometry.RaycastingScene()
    table = trimesh.creation.box(extents=[1.5, 1.5, 0.01])
    table.apply_translation([0.5, 0, -0.005])
    for mesh, T in [(table, np.eye(4)), *meshes]:
        m = mesh.copy()
        m.apply_transform(T)
        scene.add_triangles(o3d.core.Tensor(np.asarray(m.vertices, np.float32)),
                            o3d.core.Tensor(np.asarray(m.faces, np.uint32)))
    K = intrinsics(WIDTH, HEIGHT, 45.0)
    frames = {}
    for i, eye in enumerate(eyes):
        T_wc = look_at(eye, np.array([0.5, 0.0, 0.03]))
        v, u = np.mgrid[0:HEIGHT, 0:WIDTH]
        dirs_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones(u.shape)], axis=-1)
        dirs = dirs_cam @ T_wc[:3, :3].T  # z = 1 in the camera: the ray parameter is the depth
        origins = np.broadcast_to(T_wc[:3, 3], dirs.shape)
        rays = o3d.core.Tensor(np.concatenate([origins, dirs], axis=-1).astype(np.float32))
        depth = scene.cast_rays(rays)["t_hit"].numpy()
        depth[~np.isfinite(depth)] = 0.0
        frames[f"cam{i}"] = CameraFrame(f"cam{i}", np.zeros((HEIGHT, WIDTH, 3), np.uint8),
                                        depth.astype(np.float32), K, T_wc)
    return Observation(instruction, frames)
