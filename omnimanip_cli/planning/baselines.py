"""The ReKep-style baselines on the same losses: scipy's SLSQP from one start, and dual annealing (a global
search over the bounded pose) followed by SLSQP, as ReKep solves its subgoals.

The pose is (t, r) with r a rotation vector (R = exp([r]x)), bounded by the TCP workspace and [-pi, pi]^3;
the objective and its gradient are the torch loss of planning/losses.py (one pose at a time).
"""

from __future__ import annotations

import time

import numpy as np
import torch
from scipy.optimize import Bounds, dual_annealing, minimize
from scipy.spatial.transform import Rotation

from omnimanip_cli.planning.config import BaselineParams, TrajectoryParams
from omnimanip_cli.planning.losses import TorchLoss
from omnimanip_cli.planning.optimize import PoseSolution, solutions_from
from omnimanip_cli.planning.rotations import matrix_from_rotvec


class _Objective:
    """f(x) and its gradient for scipy, counting evaluations."""

    def __init__(self, loss: TorchLoss) -> None:
        self.loss = loss
        self.calls = 0

    def pose(self, x: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        v = torch.as_tensor(np.asarray(x, float))
        return v[None, :3], matrix_from_rotvec(v[None, 3:])

    def value(self, x: np.ndarray) -> float:
        self.calls += 1
        with torch.no_grad():
            t, R = self.pose(x)
            return float(self.loss(t, R).total[0])

    def value_and_grad(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        self.calls += 1
        v = torch.tensor(np.asarray(x, float), requires_grad=True)
        total = self.loss(v[None, :3], matrix_from_rotvec(v[None, 3:])).total[0]
        (g,) = torch.autograd.grad(total, v)
        return float(total.detach()), g.numpy()


def pose_bounds(trajectory: TrajectoryParams, table_z: float) -> Bounds:
    lo = np.concatenate([np.asarray(trajectory.workspace_min, float) + [0, 0, table_z], [-np.pi] * 3])
    hi = np.concatenate([np.asarray(trajectory.workspace_max, float) + [0, 0, table_z], [np.pi] * 3])
    return Bounds(lo, hi)


def optimize_scipy(loss: TorchLoss, start: np.ndarray, method: str, params: BaselineParams,
                   trajectory: TrajectoryParams) -> list[PoseSolution]:
    """``method`` slsqp: SLSQP from ``start``; dual_annealing: dual annealing from it, then SLSQP."""
    t0 = time.perf_counter()
    table_z = loss.problem.table.z if loss.problem.table is not None else 0.0
    bounds = pose_bounds(trajectory, table_z)
    x0 = np.concatenate([start[:3, 3], Rotation.from_matrix(start[:3, :3]).as_rotvec()])
    x0 = np.clip(x0, bounds.lb, bounds.ub)
    f = _Objective(loss)
    iterations = 0
    if method == "dual_annealing":
        res = dual_annealing(f.value, bounds=list(zip(bounds.lb, bounds.ub, strict=True)), x0=x0,
                             maxiter=params.annealing_maxiter, maxfun=params.annealing_maxfun, seed=params.seed,
                             minimizer_kwargs={"method": "SLSQP", "options": {"maxiter": params.maxiter}})
        x0, iterations = res.x, int(res.nit)
    elif method != "slsqp":
        raise ValueError(f"unknown scipy method {method!r}")
    res = minimize(f.value_and_grad, x0, jac=True, method="SLSQP", bounds=bounds,
                   options={"maxiter": params.maxiter, "ftol": 1e-10})
    iterations += int(res.nit)
    t, R = f.pose(res.x)
    sols = solutions_from(loss, t, R, iterations, time.perf_counter() - t0, method)
    for s in sols:
        s.extra["evaluations"] = float(f.calls)
    return sols
