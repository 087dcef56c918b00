"""The torch solvers on a pour target: multi-start cold solves meet the constraint; a warm re-solve from a
nearby pose takes fewer iterations than a cold one."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.losses import PoseProblem, TorchLoss
from omnimanip_cli.planning.optimize import optimize_adam, optimize_lm
from omnimanip_cli.planning.targets import cold_starts, solve_target
from tests.planning.test_losses import pour_problem  # noqa: F401 (fixture)

CFG = SolveConfig()


def test_cold_multi_start_meets_the_constraint_and_warm_start_needs_fewer_iterations(
        pour_problem: PoseProblem) -> None:  # noqa: F811
    loss = TorchLoss(pour_problem)
    starts = cold_starts(pour_problem, CFG.optimize.cold_starts)
    cold, cold_iters = optimize_lm(loss, starts, CFG.optimize.cold_iterations)
    best = cold[0]
    assert best.met and best.distance_m < 0.01 and best.angle_deg < 8.0 and best.depth <= 0.004
    # the scene moved a little (a tracked cup, 1 cm): re-solve from the last solution
    moved = best.T_world_tcp.copy()
    moved[:3, 3] += [0.01, 0.005, 0.0]
    warm, warm_iters = optimize_lm(loss, [moved], CFG.optimize.cold_iterations)
    assert warm[0].met
    assert warm_iters < cold_iters
    assert warm[0].losses["total"] <= best.losses["total"] * 1.05


def test_adam_on_the_6d_rotation_descends_the_same_loss(pour_problem: PoseProblem) -> None:  # noqa: F811
    loss = TorchLoss(pour_problem)
    start = cold_starts(pour_problem, 1)
    before = loss.problem.T_current
    sols, iters = optimize_adam(loss, start, 60, CFG.optimize.lr)
    first, _ = optimize_adam(loss, start, 1, CFG.optimize.lr)
    assert iters == 60 and sols[0].losses["total"] < first[0].losses["total"]
    assert np.allclose(loss.problem.T_current, before)


def test_solve_target_tries_the_warm_pose_first(pour_problem: PoseProblem) -> None:  # noqa: F811
    cold = solve_target(pour_problem, CFG)
    warm = solve_target(pour_problem, CFG, warm=cold[0].T_world_tcp)
    assert warm[0].met and len(warm) == 1 and len(cold) == CFG.optimize.cold_starts
