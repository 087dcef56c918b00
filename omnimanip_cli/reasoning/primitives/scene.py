"""What the primitives stage knows of the perceived scene: task objects with canonical meshes and poses, the
cameras, the instance masks and the support plane. Built by the stage from artifacts; no run directory here."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.primitives import ObjectParts


@dataclass
class PerceivedObject:
    label: str
    instance_id: int
    vertices: np.ndarray  # canonical frame
    faces: np.ndarray
    T_world_canon: np.ndarray
    extents: np.ndarray
    symmetry: str
    open_top: bool | None
    rgb: tuple[float, float, float] = (0.6, 0.6, 0.6)
    parts: ObjectParts | None = None
    observed: np.ndarray | None = None  # the points the cameras saw of it, canonical frame

    def to_world(self, p: np.ndarray) -> np.ndarray:
        return self.T_world_canon[:3, :3] @ np.asarray(p, float) + self.T_world_canon[:3, 3]

    def dir_to_world(self, v: np.ndarray) -> np.ndarray:
        w = self.T_world_canon[:3, :3] @ np.asarray(v, float)
        return w / np.linalg.norm(w)


@dataclass
class PerceivedScene:
    objects: dict[str, PerceivedObject]
    frames: dict[str, CameraFrame]
    masks: dict[str, np.ndarray]  # camera -> instance label image
    plane_normal: np.ndarray
    plane_offset: float
    obstacles: dict[str, PerceivedObject] = field(default_factory=dict)  # posed meshes that are not task objects
