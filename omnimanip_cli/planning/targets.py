"""The end-effector target of a stage: a PoseProblem, its starts, and the configured optimiser.

Starts of a cold solve: the current TCP orientation turned about the passive direction (and about world
up) in equal steps, each placed so that the active point lands on the constraint's goal point; a warm
solve starts from one pose (rrc's outcome through the grasp, or the last solution).
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.transforms import apply, axis_angle, pose
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.losses import PoseProblem, TorchLoss
from omnimanip_cli.planning.optimize import PoseSolution, optimize_adam, optimize_lm


def goal_point(problem: PoseProblem) -> np.ndarray:
    """Where the constraint wants the active point (world): the passive point, offset along the passive
    direction for a passive_direction distance term."""
    c = problem.constraint
    Tp = np.asarray(problem.T_world_passive, float)
    p = apply(Tp, np.asarray(c.passive.p, float))
    if c.distance is not None and c.distance.along == "passive_direction":
        v = Tp[:3, :3] @ np.asarray(c.passive.v, float)
        p = p + c.distance.target * v / np.linalg.norm(v)
    return p


def cold_starts(problem: PoseProblem, count: int) -> list[np.ndarray]:
    """``count`` TCP poses: the current orientation turned about the passive direction and world up."""
    c = problem.constraint
    Tp = np.asarray(problem.T_world_passive, float)
    v_pass = Tp[:3, :3] @ np.asarray(c.passive.v, float)
    p_act_tcp = apply(problem.T_tcp_active, np.asarray(c.active.p, float))
    goal = goal_point(problem)
    R0 = np.asarray(problem.T_current, float)[:3, :3]
    axes = [v_pass / np.linalg.norm(v_pass), np.array([0.0, 0.0, 1.0])]
    out = []
    for k in range(count):
        axis = axes[k % 2]
        angle = 2 * np.pi * (k // 2) / max(1, (count + 1) // 2)
        R = axis_angle(axis, angle) @ R0
        out.append(pose(R, goal - R @ p_act_tcp))
    return out


def solve_target(problem: PoseProblem, config: SolveConfig, warm: np.ndarray | None = None,
                 ) -> list[PoseSolution]:
    """Solutions best first (met ones first) with the configured optimiser; a warm pose is tried alone first
    and the cold multi-start runs only when it does not meet the constraint."""
    p = config.optimize
    loss = TorchLoss(problem)
    if config.optimizer in ("slsqp", "dual_annealing"):
        from omnimanip_cli.planning.baselines import optimize_scipy

        start = warm if warm is not None else cold_starts(problem, 1)[0]
        return optimize_scipy(loss, start, config.optimizer, config.baseline, config.trajectory)

    def run(starts: list[np.ndarray], iterations: int) -> list[PoseSolution]:
        if p.method == "adam":
            return optimize_adam(loss, starts, p.adam_iterations, p.lr, p.stop_gradient)[0]
        return optimize_lm(loss, starts, iterations, p.stop_gain)[0]

    if warm is not None:
        sols = run([warm], p.warm_iterations)
        if sols[0].met:
            return sols
    return run(cold_starts(problem, p.cold_starts), p.cold_iterations)
