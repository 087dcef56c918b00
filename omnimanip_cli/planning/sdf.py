"""Signed distance fields of perceived meshes on a voxel grid, queried in numpy and (differentiably) in torch.

The grid lives in the object's own frame (canonical), so it stays tight around the object; a query
outside the grid adds the distance to the grid's box to the border value (an upper bound far away, exact
enough for keep-out margins of centimetres). Negative inside the surface.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import open3d as o3d
import torch

from omnimanip_cli.planning.config import SDFParams


@dataclass
class SDFGrid:
    origin: np.ndarray  # (3,) corner of the grid, object frame
    voxel: np.ndarray  # (3,) spacing per axis, m
    values: np.ndarray  # (nx, ny, nz) float32 signed distances at the grid nodes
    _torch: torch.Tensor | None = field(default=None, repr=False)

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(n) for n in self.values.shape)  # type: ignore[return-value]

    @property
    def upper(self) -> np.ndarray:
        return self.origin + self.voxel * (np.asarray(self.shape) - 1)

    def query(self, points: np.ndarray) -> np.ndarray:
        """Signed distances (N,) of points (N, 3) in the object frame (trilinear)."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        clamped = np.clip(p, self.origin, self.upper)
        outside = np.linalg.norm(p - clamped, axis=1)
        u = (clamped - self.origin) / self.voxel
        i0 = np.clip(np.floor(u).astype(int), 0, np.asarray(self.shape) - 2)
        f = u - i0
        v = self.values
        out = np.zeros(len(p))
        for dx in (0, 1):
            wx = f[:, 0] if dx else 1 - f[:, 0]
            for dy in (0, 1):
                wy = f[:, 1] if dy else 1 - f[:, 1]
                for dz in (0, 1):
                    wz = f[:, 2] if dz else 1 - f[:, 2]
                    out += wx * wy * wz * v[i0[:, 0] + dx, i0[:, 1] + dy, i0[:, 2] + dz]
        return out + outside

    def torch_values(self) -> torch.Tensor:
        """The grid as grid_sample wants it: (1, 4, nz, ny, nx), channel 0 the distance, 1-3 its gradient."""
        if self._torch is None:
            grads = np.gradient(self.values.astype(np.float64), *self.voxel)
            stack = np.stack([self.values, *grads]).transpose(0, 3, 2, 1)  # (4, nz, ny, nx)
            self._torch = torch.as_tensor(np.ascontiguousarray(stack), dtype=torch.float64)[None]
        return self._torch

    def query_torch(self, points: torch.Tensor, gradient: bool = False) -> torch.Tensor | tuple[torch.Tensor, ...]:
        """Signed distances of points (..., 3) in the object frame, differentiable in the points (autograd);
        with ``gradient`` also the field's gradient (..., 3) interpolated from the grid (no autograd needed)."""
        shape = points.shape[:-1]
        p = points.reshape(-1, 3)
        lo = torch.as_tensor(self.origin, dtype=p.dtype)
        hi = torch.as_tensor(self.upper, dtype=p.dtype)
        clamped = torch.maximum(torch.minimum(p, hi), lo)
        away = p - clamped
        # distance outside the box; the small epsilon keeps the norm's gradient finite at zero
        outside = torch.sqrt((away * away).sum(-1) + 1e-12) - 1e-6
        g = 2.0 * (clamped - lo) / (hi - lo) - 1.0
        sampled = torch.nn.functional.grid_sample(self.torch_values(), g.view(1, -1, 1, 1, 3), mode="bilinear",
                                                  padding_mode="border", align_corners=True).view(4, -1)
        d = (sampled[0] + outside).view(shape)
        if not gradient:
            return d
        inside = (away == 0).to(p.dtype)
        grad = sampled[1:].T * inside + away / (outside[:, None] + 1e-6)
        return d, grad.view(*shape, 3)


def build_sdf(vertices: np.ndarray, faces: np.ndarray, params: SDFParams) -> SDFGrid:
    """The signed distance field of a closed mesh (object frame) with open3d's RaycastingScene."""
    v = np.asarray(vertices, dtype=np.float32)
    lo, hi = v.min(axis=0) - params.padding, v.max(axis=0) + params.padding
    cells = np.maximum(np.ceil((hi - lo) / params.voxel).astype(int) + 1, 2)
    cells = np.minimum(cells, params.max_cells)
    voxel = (hi - lo) / (cells - 1)
    axes = [lo[i] + voxel[i] * np.arange(cells[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3).astype(np.float32)
    scene = raycasting_scene(vertices, faces)
    values = scene.compute_signed_distance(o3d.core.Tensor(grid)).numpy().reshape(tuple(cells))
    return SDFGrid(origin=lo.astype(float), voxel=voxel.astype(float), values=values.astype(np.float32))


def raycasting_scene(vertices: np.ndarray, faces: np.ndarray) -> o3d.t.geometry.RaycastingScene:
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(vertices, dtype=np.float32)),
                        o3d.core.Tensor(np.asarray(faces, dtype=np.uint32)))
    return scene
