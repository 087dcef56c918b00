"""Synthetic tabletop scenes rendered by ray casting, for tests and demos without the simulator.

Objects are trimesh meshes given in their canonical frame (origin at the bottom centre, +z up, +x
towards a handle); a scene places them on a table and renders RGB-D with exact label images.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.geometry.camera import intrinsics, look_at


def box(lx: float, ly: float, lz: float) -> trimesh.Trimesh:
    m = trimesh.creation.box((lx, ly, lz))
    m.apply_translation((0, 0, lz / 2))
    return m


def cylinder(radius: float, height: float, sections: int = 48) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=radius, height=height, sections=sections)
    m.apply_translation((0, 0, height / 2))
    return m


def cup(radius: float = 0.03, height: float = 0.08, wall: float = 0.005, base: float = 0.006,
        handle: bool = True) -> trimesh.Trimesh:
    """An open cylinder on a base disc with a C-shaped handle on +x (three boxes)."""
    parts = [cylinder(radius, base)]
    ring = trimesh.creation.annulus(r_min=radius - wall, r_max=radius, height=height - base, sections=48)
    ring.apply_translation((0, 0, base + (height - base) / 2))
    parts.append(ring)
    if handle:
        reach, t = 0.022, 0.008
        for z in (0.25 * height + t / 2, 0.8 * height - t / 2):
            spoke = box(reach + t, t * 1.4, t)
            spoke.apply_translation((radius - 0.002 + (reach + t) / 2, 0, z - t / 2))
            parts.append(spoke)
        bar = box(t, t * 1.4, 0.55 * height)
        bar.apply_translation((radius - 0.002 + reach + t / 2, 0, 0.25 * height))
        parts.append(bar)
    return trimesh.util.concatenate(parts)


def orbit_camera(target: np.ndarray, distance: float, elevation_deg: float, azimuth_deg: float) -> np.ndarray:
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    eye = np.asarray(target, float) + distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az),
                                                            np.sin(el)])
    return look_at(eye, target)


@dataclass
class SceneObject:
    name: str
    mesh: trimesh.Trimesh  # canonical frame
    T_world_obj: np.ndarray
    rgb: tuple[float, float, float]

    def world_mesh(self) -> trimesh.Trimesh:
        m = self.mesh.copy()
        m.apply_transform(self.T_world_obj)
        return m


@dataclass
class SyntheticScene:
    objects: list[SceneObject]
    table_size: float = 1.0
    table_rgb: tuple[float, float, float] = (0.55, 0.45, 0.35)
    light: np.ndarray = field(default_factory=lambda: np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0]))

    def render(self, name: str, K: np.ndarray, T_world_cam: np.ndarray, width: int, height: int
               ) -> tuple[CameraFrame, np.ndarray]:
        """(camera frame, label image) where label = object index + 1, 0 = table or nothing."""
        import open3d as o3d

        scene = o3d.t.geometry.RaycastingScene()
        table = box(self.table_size, self.table_size, 0.02)
        table.apply_translation((0.5, 0, -0.02))
        meshes = [table] + [o.world_mesh() for o in self.objects]
        colors = [self.table_rgb] + [o.rgb for o in self.objects]
        for m in meshes:
            scene.add_triangles(o3d.core.Tensor(np.asarray(m.vertices, np.float32)),
                                o3d.core.Tensor(np.asarray(m.faces, np.uint32)))
        u, v = np.meshgrid(np.arange(width), np.arange(height))
        d_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u, float)], axis=-1)
        d_world = d_cam.reshape(-1, 3) @ T_world_cam[:3, :3].T
        rays = np.concatenate([np.broadcast_to(T_world_cam[:3, 3], d_world.shape), d_world], axis=1)
        hit = scene.cast_rays(o3d.core.Tensor(rays.astype(np.float32)))
        t = hit["t_hit"].numpy()
        gid = hit["geometry_ids"].numpy().astype(np.int64)
        normals = hit["primitive_normals"].numpy()
        valid = np.isfinite(t)
        depth = np.where(valid, t, 0.0).astype(np.float32).reshape(height, width)
        shade = 0.45 + 0.55 * np.abs(normals @ self.light)
        palette = np.asarray(colors, float)
        rgb = np.zeros((width * height, 3))
        rgb[valid] = palette[gid[valid]] * shade[valid, None]
        labels = np.where(valid, gid, 0).astype(np.int32).reshape(height, width)
        frame = CameraFrame(name=name, rgb=(np.clip(rgb, 0, 1) * 255).astype(np.uint8).reshape(height, width, 3),
                            depth=depth, K=K, T_world_cam=T_world_cam)
        return frame, labels


def yaw_pose(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = (x, y, z)
    return T


def demo_scene(seed: int = 0) -> SyntheticScene:
    """A cup with a handle, a box and a can at seeded positions and yaws."""
    rng = np.random.default_rng(seed)
    spots = [(0.45, -0.12), (0.55, 0.1), (0.62, -0.05)]
    yaws = rng.uniform(-np.pi, np.pi, 3)
    return SyntheticScene(objects=[
        SceneObject("cup", cup(), yaw_pose(*spots[0], yaws[0]), (0.9, 0.9, 0.88)),
        SceneObject("block", box(0.06, 0.04, 0.05), yaw_pose(*spots[1], yaws[1]), (0.85, 0.12, 0.1)),
        SceneObject("can", cylinder(0.03, 0.1), yaw_pose(*spots[2], yaws[2]), (0.15, 0.35, 0.85)),
    ])


def render_views(scene: SyntheticScene, width: int = 160, height: int = 120,
                 elevations: tuple[float, ...] = (45.0, 80.0), azimuths: tuple[float, ...] = (180.0, 200.0),
                 distance: float = 0.6
                 ) -> tuple[list[CameraFrame], dict[str, np.ndarray]]:
    """Frames from cameras on an orbit around the workspace centre, with their label images."""
    K = intrinsics(width, height, 50.0)
    target = np.array([0.55, 0.0, 0.03])
    frames, labels = [], {}
    for i, (el, az) in enumerate(zip(elevations, azimuths, strict=False)):
        name = f"cam{i}"
        frame, lab = scene.render(name, K, orbit_camera(target, distance, el, az), width, height)
        frames.append(frame)
        labels[name] = lab
    return frames, labels


def demo_observation(seed: int = 0, width: int = 160, height: int = 120,
                     instruction: str = "pick up the cup") -> tuple[Observation, dict[str, np.ndarray], SyntheticScene]:
    """An Observation of :func:`demo_scene` from two cameras, its label images and the scene."""
    scene = demo_scene(seed)
    frames, labels = render_views(scene, width, height)
    return Observation(instruction=instruction, cameras={f.name: f for f in frames}), labels, scene
