"""Rotation parameterisations for the pose optimisers, in torch.

The continuous 6D representation (two columns, Gram-Schmidt; Zhou et al. 2019) for the torch optimiser,
the rotation vector (Rodrigues) for the scipy baselines, both batched over leading dimensions.
"""

from __future__ import annotations

import numpy as np
import torch


def matrix_from_6d(r6: torch.Tensor) -> torch.Tensor:
    """(..., 6) -> (..., 3, 3): the first two columns a1, a2 made orthonormal, the third their cross product."""
    a1, a2 = r6[..., :3], r6[..., 3:]
    b1 = a1 / torch.linalg.norm(a1, dim=-1, keepdim=True)
    b2 = a2 - (b1 * a2).sum(-1, keepdim=True) * b1
    b2 = b2 / torch.linalg.norm(b2, dim=-1, keepdim=True)
    b3 = torch.cross(b1, b2, dim=-1)
    return torch.stack([b1, b2, b3], dim=-1)


def sixd_from_matrix(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 6): the first two columns."""
    R = np.asarray(R, dtype=float)
    return np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)


def matrix_from_rotvec(r: torch.Tensor) -> torch.Tensor:
    """(..., 3) rotation vectors -> (..., 3, 3), smooth through zero."""
    theta2 = (r * r).sum(-1, keepdim=True)
    theta = torch.sqrt(theta2 + 1e-18)
    small = theta2 < 1e-8
    # sin(t)/t and (1-cos t)/t^2 with their series near zero
    a = torch.where(small, 1.0 - theta2 / 6.0, torch.sin(theta) / theta)
    b = torch.where(small, 0.5 - theta2 / 24.0, (1.0 - torch.cos(theta)) / (theta2 + 1e-18))
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    zero = torch.zeros_like(x)
    K = torch.stack([zero, -z, y, z, zero, -x, -y, x, zero], dim=-1).view(*r.shape[:-1], 3, 3)
    eye = torch.eye(3, dtype=r.dtype).expand(K.shape)
    return eye + a[..., None] * K + b[..., None] * (K @ K)
