"""Point candidates of the task objects in the world, each tagged visible or not per camera."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.camera import project
from omnimanip_cli.geometry.primitives import PointCandidate, object_parts
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject

VISIBLE_DEPTH_SLACK = 0.012  # m: a reading this far in front of the point still counts as seeing it
MASK_RADIUS_PX = 2  # the point's pixel or one this close must belong to the object's mask


@dataclass
class WorldCandidate:
    id: str
    object: str
    instance_id: int
    c: PointCandidate
    p_world: np.ndarray
    visible_in: list[str]

    @property
    def visible(self) -> bool:
        return bool(self.visible_in)


def visible_in(p_world: np.ndarray, instance_id: int, frames: dict[str, CameraFrame],
               masks: dict[str, np.ndarray]) -> list[str]:
    """Cameras in which ``p_world`` is seen: it projects into the image, onto the object's mask (or next to
    it), and the depth reading there is not much in front of it (nothing occludes it)."""
    out = []
    for name, f in frames.items():
        uv, z = project(np.asarray(p_world)[None], f.K, f.T_world_cam)
        u, v, zc = float(uv[0, 0]), float(uv[0, 1]), float(z[0])
        if not (zc > 0 and 0 <= u < f.width and 0 <= v < f.height):
            continue
        iu, iv = int(round(u)), int(round(v))
        r = MASK_RADIUS_PX
        v0, v1, u0, u1 = max(0, iv - r), min(f.height, iv + r + 1), max(0, iu - r), min(f.width, iu + r + 1)
        mask = masks.get(name)
        if mask is None or not np.any(mask[v0:v1, u0:u1] == instance_id):
            continue
        d = f.depth[v0:v1, u0:u1]
        d = d[d > 0]
        if len(d) and float(np.max(d)) >= zc - VISIBLE_DEPTH_SLACK:
            out.append(name)
    return out


def ensure_parts(obj: PerceivedObject) -> None:
    """The object's parts and candidates, computed once (deterministic: the same as primitives saw)."""
    if obj.parts is None:
        obj.parts = object_parts(obj.vertices, obj.faces, open_top=obj.open_top, seed=obj.instance_id,
                                 observed=obj.observed)


def object_candidates(obj: PerceivedObject, frames: dict[str, CameraFrame], masks: dict[str, np.ndarray]
                      ) -> list[WorldCandidate]:
    """Candidates on ``obj``'s canonical mesh (computed once and kept on the object), placed in the world."""
    ensure_parts(obj)
    assert obj.parts is not None
    out = []
    for c in obj.parts.candidates:
        pw = obj.to_world(c.p)
        out.append(WorldCandidate(f"{obj.label}/{c.name}", obj.label, obj.instance_id, c, pw,
                                  visible_in(pw, obj.instance_id, frames, masks)))
    return out
