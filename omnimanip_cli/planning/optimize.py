"""The torch pose optimisers: a batch of starts descends L_C + L_collision + L_path together.

- ``optimize_lm`` (the default): Levenberg-Marquardt on the loss's residuals (planning/losses.py), batched,
  with updates in the tangent space of the pose (t + dt, exp([dw]x) R): a few iterations where first-order
  steps need hundreds;
- ``optimize_adam``: first-order descent on (t, 6D rotation) (the continuous parameterisation), kept for
  comparison in ``bench solve``.
A cold solve runs many starts (multi-start); a warm re-solve runs one, from the last solution.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import torch

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.planning.losses import LossTerms, TorchLoss, residuals
from omnimanip_cli.planning.rotations import matrix_from_6d, matrix_from_rotvec, sixd_from_matrix


@dataclass
class PoseSolution:
    T_world_tcp: np.ndarray
    losses: dict[str, float]
    distance_m: float | None
    angle_deg: float | None
    depth: float  # deepest collision point inside its margin, m
    met: bool  # constraint within tolerance and depth within the collision tolerance
    iterations: int
    seconds: float
    optimizer: str
    start: int = 0
    extra: dict[str, float] = field(default_factory=dict)


def solutions_from(loss: TorchLoss, t: torch.Tensor, R: torch.Tensor, iterations: int, seconds: float,
                   optimizer: str) -> list[PoseSolution]:
    """One PoseSolution per batch row, best (lowest total) first."""
    with torch.no_grad():
        terms = loss(t, R)
    out = []
    c = loss.problem.constraint
    for b in range(t.shape[0]):
        T = pose(R[b].numpy(), t[b].numpy())
        d = float(terms.distance_m[b]) if c.distance is not None else None
        a = float(terms.angle_deg[b]) if c.angle is not None else None
        depth = float(terms.depth[b])
        met = ((d is None or d <= c.distance.tolerance) and (a is None or a <= c.angle.tolerance_deg)  # type: ignore[union-attr]
               and depth <= loss.problem.collision_tolerance)
        out.append(PoseSolution(T, _loss_dict(terms, b), d, a, depth, bool(met), iterations, seconds, optimizer, b))
    return sorted(out, key=lambda s: (not s.met, s.losses["total"]))


def _loss_dict(terms: LossTerms, b: int) -> dict[str, float]:
    return {"L_C": float(terms.constraint[b]), "L_C_distance": float(terms.distance[b]),
            "L_C_angle": float(terms.angle[b]), "L_collision": float(terms.collision[b]),
            "L_path": float(terms.path[b]), "total": float(terms.total[b])}


def optimize_adam(loss: TorchLoss, starts: list[np.ndarray], iterations: int, lr: float,
                   stop: float = 1e-5) -> tuple[list[PoseSolution], int]:
    """Adam on (t, 6D rotation) for every start at once; stops when no start moves more than ``stop``.

    Returns the solutions (best first) and the iterations run."""
    t0 = time.perf_counter()
    S = np.stack([np.asarray(T, float) for T in starts])
    t = torch.tensor(S[:, :3, 3], dtype=torch.float64, requires_grad=True)
    r6 = torch.tensor(sixd_from_matrix(S[:, :3, :3]), dtype=torch.float64, requires_grad=True)
    opt = torch.optim.Adam([t, r6], lr=lr)
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=0.97)
    done = 0
    for it in range(1, iterations + 1):
        done = it
        prev_t, prev_r = t.detach().clone(), r6.detach().clone()
        opt.zero_grad(set_to_none=True)
        terms = loss(t, matrix_from_6d(r6))
        terms.total.sum().backward()
        opt.step()
        sched.step()
        with torch.no_grad():  # keep the 6D columns well conditioned
            r6[:, :3] /= torch.linalg.norm(r6[:, :3], dim=-1, keepdim=True)
            r6[:, 3:] /= torch.linalg.norm(r6[:, 3:], dim=-1, keepdim=True)
            step = max(float((t - prev_t).abs().max()), float((r6 - prev_r).abs().max()))
        if step < stop:
            break
    with torch.no_grad():
        R = matrix_from_6d(r6)
    seconds = time.perf_counter() - t0
    return solutions_from(loss, t.detach(), R, done, seconds, "torch-adam"), done


def optimize_lm(loss: TorchLoss, starts: list[np.ndarray], iterations: int, tolerance: float = 5e-3,
                damping: float = 1e-3, prune: tuple[int, int] | None = (6, 4)) -> tuple[list[PoseSolution], int]:
    """Batched Levenberg-Marquardt from every start; a start stops when its cost stops falling (an accepted
    step gains less than ``tolerance`` of it, or a rejected step was below 10 um / 10 urad).
    ``prune`` (after, keep): after that many iterations only the ``keep`` lowest-cost starts go on (the others
    are reported as they are). Returns the solutions (best first) and the iterations run."""
    t0 = time.perf_counter()
    S = np.stack([np.asarray(T, float) for T in starts])
    t = torch.tensor(S[:, :3, 3], dtype=torch.float64)
    R = torch.tensor(S[:, :3, :3], dtype=torch.float64)
    B = t.shape[0]
    lam = torch.full((B,), damping, dtype=torch.float64)
    active = torch.ones(B, dtype=torch.bool)
    res = residuals(loss, t, R)
    cost = (res.r * res.r).sum(-1)
    eye = torch.eye(6, dtype=torch.float64)
    done = 0
    for it in range(1, iterations + 1):
        done = it
        J, r = res.J, res.r
        H = J.transpose(1, 2) @ J
        g = (J.transpose(1, 2) @ r[..., None])[..., 0]
        Hd = H + lam[:, None, None] * (torch.diagonal(H, dim1=1, dim2=2)[..., None] * eye + 1e-6 * eye)
        step = -torch.linalg.solve(Hd, g)
        step = torch.where(active[:, None], step, torch.zeros_like(step))
        t_new = t + step[:, :3]
        R_new = matrix_from_rotvec(step[:, 3:]) @ R
        res_new = residuals(loss, t_new, R_new)
        cost_new = (res_new.r * res_new.r).sum(-1)
        better = (cost_new < cost) & active
        gain = (cost - cost_new) / torch.clamp(cost, min=1e-12)
        t = torch.where(better[:, None], t_new, t)
        R = torch.where(better[:, None, None], R_new, R)
        res = Residuals_select(better, res_new, res)
        lam = torch.where(better, lam / 3.0, lam * 4.0).clamp(1e-9, 1e9)
        tiny = step.abs().amax(-1) < 1e-5
        converged = (better & (gain < tolerance)) | (~better & tiny) | (lam >= 1e6)
        cost = torch.where(better, cost_new, cost)
        active = active & ~converged
        if prune is not None and it == prune[0] and int(active.sum()) > prune[1]:
            rank = torch.where(active, cost, torch.full_like(cost, float("inf"))).argsort()
            keep = torch.zeros_like(active)
            keep[rank[:prune[1]]] = True
            active = active & keep
        if not bool(active.any()):
            break
    seconds = time.perf_counter() - t0
    return solutions_from(loss, t, R, done, seconds, "torch"), done


def Residuals_select(mask: torch.Tensor, a, b):  # noqa: N802 (mirrors the dataclass it builds)
    """Row-wise choice between two Residuals (a where ``mask``)."""
    from omnimanip_cli.planning.losses import Residuals

    J = torch.where(mask[:, None, None], a.J, b.J)
    r = torch.where(mask[:, None], a.r, b.r)
    return Residuals(r, J, a.terms)
