"""The images a reasoner grounds points on (SCAFFOLD-style labelled grids, paper 3.2):

- ``grid``: a crop of the observation around the object (the camera that sees most of it), grid overlaid;
- ``primary`` and ``orthogonal``: renders of the canonical mesh alone, from the side the camera saw and from
  90 degrees round, grid overlaid: invisible points (an opening's centre, a hidden spout) are reasoned here.
Each view maps a grid cell back to 3D: by the observed depth (``grid``) or the render's depth.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from omnimanip_cli.geometry.camera import intrinsics, look_at, project
from omnimanip_cli.geometry.transforms import invert
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject, PerceivedScene
from omnimanip_cli.reasoning.visual.grid import CartesianGrid
from omnimanip_cli.render.scene import PerceivedScene as RenderScene

VIEW_SIZE = 256  # px, square
CROP_MARGIN = 0.4  # of the mask's bounding box, on each side
RENDER_FOVY = 40.0
RENDER_ELEVATION = 35.0


@dataclass
class GroundingView:
    """One image the reasoner sees, with what is needed to lift a cell back to the object's canonical frame."""

    name: str
    image: np.ndarray  # with the grid drawn
    plain: np.ndarray  # without it (arrows are drawn on this one)
    grid: CartesianGrid
    K: np.ndarray  # of the (cropped, resized) image
    T_world_cam: np.ndarray  # world frame (grid view) or canonical frame (renders)
    depth: np.ndarray
    on_object: np.ndarray  # bool mask of the object's pixels
    in_canonical: bool  # poses and depths are in the object's canonical frame (renders)

    def cell_of(self, p: np.ndarray) -> str | None:
        uv, z = project(np.asarray(p, float)[None], self.K, self.T_world_cam)
        u, v = float(uv[0, 0]), float(uv[0, 1])
        if z[0] <= 0 or not (0 <= u < self.grid.width and 0 <= v < self.grid.height):
            return None
        return self.grid.label_at(u, v)

    def lift(self, cell: str) -> np.ndarray | None:
        """The 3D point (this view's frame) under the object pixels of ``cell`` nearest its centre, or None
        when the cell holds no pixel of the object."""
        u0, v0, u1, v1 = self.grid.cell_bounds(cell)
        obj = self.on_object[v0:v1, u0:u1] & (self.depth[v0:v1, u0:u1] > 0)
        if not obj.any():
            return None
        rows, cols = np.nonzero(obj)
        cu, cv = (u0 + u1 - 1) / 2.0, (v0 + v1 - 1) / 2.0
        k = int(np.argmin((cols + u0 - cu) ** 2 + (rows + v0 - cv) ** 2))
        u, v = cols[k] + u0, rows[k] + v0
        z = float(self.depth[v, u])
        x = (u - self.K[0, 2]) * z / self.K[0, 0]
        y = (v - self.K[1, 2]) * z / self.K[1, 1]
        return self.T_world_cam[:3, :3] @ np.array([x, y, z]) + self.T_world_cam[:3, 3]


def _best_camera(obj: PerceivedObject, scene: PerceivedScene) -> str | None:
    counts = {cam: int((m == obj.instance_id).sum()) for cam, m in scene.masks.items()}
    cam = max(counts, key=counts.get) if counts else None
    return cam if cam is not None and counts[cam] > 0 else None


def grid_view(obj: PerceivedObject, scene: PerceivedScene, rows: int) -> GroundingView | None:
    """The observation cropped around the object, square, resized to VIEW_SIZE, with the grid."""
    cam = _best_camera(obj, scene)
    if cam is None:
        return None
    f = scene.frames[cam]
    mask = scene.masks[cam] == obj.instance_id
    ys, xs = np.nonzero(mask)
    cx, cy = (xs.min() + xs.max()) / 2.0, (ys.min() + ys.max()) / 2.0
    side = max(xs.max() - xs.min(), ys.max() - ys.min(), 16) * (1.0 + 2 * CROP_MARGIN)
    x0, y0 = cx - side / 2.0, cy - side / 2.0
    scale = VIEW_SIZE / side
    # the crop as an affine warp: pixels outside the image stay black
    A = np.array([[scale, 0.0, -x0 * scale], [0.0, scale, -y0 * scale]])
    size = (VIEW_SIZE, VIEW_SIZE)
    plain = cv2.warpAffine(f.rgb, A, size, flags=cv2.INTER_LINEAR, borderValue=(0, 0, 0))
    depth = cv2.warpAffine(f.depth.astype(np.float32), A, size, flags=cv2.INTER_NEAREST, borderValue=0.0)
    on = cv2.warpAffine(mask.astype(np.uint8), A, size, flags=cv2.INTER_NEAREST, borderValue=0) > 0
    K = np.asarray(f.K, float).copy()
    K[0, 0] *= scale
    K[1, 1] *= scale
    K[0, 2] = (K[0, 2] - x0) * scale
    K[1, 2] = (K[1, 2] - y0) * scale
    grid = CartesianGrid(VIEW_SIZE, VIEW_SIZE, rows, rows)
    return GroundingView("grid", grid.draw(plain), plain, grid, K, np.asarray(f.T_world_cam, float), depth, on,
                         in_canonical=False)


def canonical_views(obj: PerceivedObject, scene: PerceivedScene, rows: int) -> list[GroundingView]:
    """Renders of the canonical mesh alone: the primary view from the side the best camera saw it from, and
    the orthogonal one 90 degrees round it; both from RENDER_ELEVATION above the horizon."""
    cam = _best_camera(obj, scene)
    if cam is not None:
        eye_world = np.asarray(scene.frames[cam].T_world_cam, float)[:3, 3]
        eye = invert(obj.T_world_canon)[:3, :3] @ eye_world + invert(obj.T_world_canon)[:3, 3]
        azimuth = float(np.degrees(np.arctan2(eye[1], eye[0])))
    else:
        azimuth = 0.0
    center = 0.5 * (obj.vertices.min(axis=0) + obj.vertices.max(axis=0))
    radius = 0.5 * float(np.linalg.norm(np.ptp(obj.vertices, axis=0)))
    distance = 1.15 * radius / np.tan(np.radians(RENDER_FOVY / 2.0))
    K = intrinsics(VIEW_SIZE, VIEW_SIZE, RENDER_FOVY)
    renderer = RenderScene(np.array([0.0, 0.0, 1.0]), 0.0)
    renderer.add(obj.label, obj.vertices, obj.faces, np.eye(4), rgb=obj.rgb)
    grid = CartesianGrid(VIEW_SIZE, VIEW_SIZE, rows, rows)
    views = []
    try:
        for name, az in (("primary", azimuth), ("orthogonal", azimuth + 90.0)):
            el, a = np.radians(RENDER_ELEVATION), np.radians(az)
            eye = center + distance * np.array([np.cos(el) * np.cos(a), np.cos(el) * np.sin(a), np.sin(el)])
            T = look_at(eye, center)
            r = renderer.render(K, T, VIEW_SIZE, VIEW_SIZE)
            views.append(GroundingView(name, grid.draw(r.rgb), r.rgb, grid, K, T, r.depth, r.ids == 0,
                                       in_canonical=True))
    finally:
        renderer.close()
    return views
