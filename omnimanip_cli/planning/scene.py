"""The planning scene: every perceived object (pose, canonical mesh, signed distance field) and the table.

Built from arrays by the solve stage; knows no run directory. Object names are the labels of the task
plan (``instance_<id>`` for an unlabelled object).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from omnimanip_cli.geometry.transforms import apply
from omnimanip_cli.planning.config import SDFParams
from omnimanip_cli.planning.sdf import SDFGrid, build_sdf


@dataclass
class SceneObject:
    name: str
    instance_id: int
    T_world_canon: np.ndarray  # (4, 4)
    vertices: np.ndarray  # (V, 3) canonical frame
    faces: np.ndarray  # (F, 3)
    sdf: SDFGrid
    observed: np.ndarray | None = None  # (K, 3) the points the cameras saw of it, canonical frame (task objects)
    _samples: dict[int, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def world_vertices(self) -> np.ndarray:
        return apply(self.T_world_canon, self.vertices)

    @property
    def world_observed(self) -> np.ndarray:
        return apply(self.T_world_canon, self.observed) if self.observed is not None else np.zeros((0, 3))

    def surface_points(self, count: int, seed: int = 0) -> np.ndarray:
        """``count`` points drawn over the canonical surface by area (cached, deterministic)."""
        if count not in self._samples:
            mesh = trimesh.Trimesh(self.vertices, self.faces, process=False)
            pts, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
            self._samples[count] = np.asarray(pts, dtype=float)
        return self._samples[count]

    def top_height(self) -> float:
        return float(self.world_vertices[:, 2].max())


@dataclass
class Table:
    normal: np.ndarray  # (3,) unit, up
    offset: float  # plane n.x + offset = 0

    def height_of(self, points: np.ndarray) -> np.ndarray:
        return np.atleast_2d(points) @ self.normal + self.offset

    @property
    def z(self) -> float:
        """Height of the plane under the workspace centre (world z where it meets x=0.5, y=0)."""
        n = self.normal
        return float(-(self.offset + n[0] * 0.5) / n[2])


@dataclass
class PlanningScene:
    objects: dict[str, SceneObject]
    table: Table

    def others(self, *exclude: str | None) -> list[SceneObject]:
        return [o for n, o in self.objects.items() if n not in exclude]

    def tallest(self, *exclude: str | None) -> float:
        heights = [o.top_height() for o in self.others(*exclude)]
        return max(heights, default=self.table.z)

    def distance(self, points_world: np.ndarray, *exclude: str | None) -> np.ndarray:
        """Signed distance (N,) of world points to the nearest object not excluded (inf when none)."""
        p = np.atleast_2d(points_world)
        best = np.full(len(p), np.inf)
        for o in self.others(*exclude):
            local = (p - o.T_world_canon[:3, 3]) @ o.T_world_canon[:3, :3]
            best = np.minimum(best, o.sdf.query(local))
        return best


def scene_object(name: str, instance_id: int, T_world_canon: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
                 params: SDFParams, observed: np.ndarray | None = None) -> SceneObject:
    return SceneObject(name, instance_id, np.asarray(T_world_canon, float), np.asarray(vertices, float),
                       np.asarray(faces, np.int64), build_sdf(vertices, faces, params),
                       None if observed is None else np.asarray(observed, float))
