"""L_C, L_collision and L_path on hand-made poses: zero where met, positive where penetrating, and the
residual Jacobian the LM solver uses matches finite differences."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from omnimanip_cli.geometry.constraints import evaluate
from omnimanip_cli.geometry.transforms import invert, pose, rot_x, rot_z
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.gripper import hand_points
from omnimanip_cli.planning.losses import Obstacle, PoseProblem, TorchLoss, residuals
from omnimanip_cli.planning.rotations import matrix_from_6d, matrix_from_rotvec, sixd_from_matrix
from tests.planning.scenes import Obj, cup_mesh, object_constraint, planning_scene

CFG = SolveConfig()


@pytest.fixture(scope="module")
def pour_problem() -> PoseProblem:
    """A pot held from above pours into a cup: spout tip 4 cm above the opening, pot axis at 110 degrees."""
    scene = planning_scene([Obj("pot", cup_mesh(0.05, 0.1), pose(None, (0.45, 0.2, 0.0))),
                            Obj("cup", cup_mesh(0.045, 0.08), pose(None, (0.5, 0.0, 0.0)))])
    c = object_constraint(1, "point_to_point", "pot", [-0.08, 0.0, 0.09], [0.0, 0.0, 1.0], "cup", [0.0, 0.0, 0.08],
                          [0.0, 0.0, 1.0], 0.04, 0.01, theta=110.0, theta_tol=8.0)
    T_tcp = pose(np.diag([1.0, -1.0, -1.0]), (0.45, 0.2, 0.15))
    pot, cup = scene.objects["pot"], scene.objects["cup"]
    return PoseProblem(c, cup.T_world_canon, invert(T_tcp) @ pot.T_world_canon, pot.surface_points(160),
                       hand_points(0.06, 120), [Obstacle(cup, 0.0, 0.01)], scene.table, 0.01, T_tcp, CFG.optimize)


def _meeting_pose(problem: PoseProblem) -> np.ndarray:
    """The TCP pose that puts the pot exactly on the constraint, tilted about world x."""
    R_pot = rot_x(np.radians(110.0))
    tip_goal = np.array([0.5, 0.0, 0.08 + 0.04])
    T_pot = pose(R_pot, tip_goal - R_pot @ np.array([-0.08, 0.0, 0.09]))
    return T_pot @ invert(problem.T_tcp_active)


def _terms(loss: TorchLoss, T: np.ndarray):
    t = torch.as_tensor(T[None, :3, 3])
    R = torch.as_tensor(T[None, :3, :3])
    return loss(t, R), residuals(loss, t, R)


def test_a_constraint_met_exactly_costs_nothing_and_agrees_with_geometry(pour_problem: PoseProblem) -> None:
    loss = TorchLoss(pour_problem)
    T = _meeting_pose(pour_problem)
    terms, res = _terms(loss, T)
    assert float(terms.constraint[0]) < 1e-10
    err = evaluate(pour_problem.constraint, T @ pour_problem.T_tcp_active, pour_problem.T_world_passive)
    assert err.met and err.distance_m < 1e-6
    # the residual form is the same loss: total = |r|^2
    assert float((res.r ** 2).sum()) == pytest.approx(float(terms.total[0]), rel=1e-9)
    # moving the pot 3 cm off the goal costs (3 / 1)^2 in units of the tolerance
    T_off = T.copy()
    T_off[:3, 3] += [0.03, 0.0, 0.0]
    off, _ = _terms(loss, T_off)
    assert float(off.distance[0]) == pytest.approx(9.0, rel=1e-3)


def test_a_penetrating_pose_has_collision_loss(pour_problem: PoseProblem) -> None:
    loss = TorchLoss(pour_problem)
    T_clear = np.asarray(pour_problem.T_current).copy()
    T_clear[2, 3] += 0.1  # lifted 10 cm, beside the cup
    T_inside = pose(np.diag([1.0, -1.0, -1.0]), (0.5, 0.0, 0.12))  # the pot's bottom inside the cup
    clear, _ = _terms(loss, T_clear)
    inside, _ = _terms(loss, T_inside)
    assert float(inside.collision[0]) > 1e-4 and float(inside.depth[0]) > 0.02
    assert float(clear.collision[0]) == 0.0 and float(clear.depth[0]) == 0.0
    below = pose(np.diag([1.0, -1.0, -1.0]), (0.8, 0.4, 0.05))  # the pot through the table, far from the cup
    table, _ = _terms(loss, below)
    assert float(table.collision[0]) > 1e-4


def test_path_loss_grows_with_distance_and_turn(pour_problem: PoseProblem) -> None:
    loss = TorchLoss(pour_problem)
    T0 = np.asarray(pour_problem.T_current)
    moved, turned = T0.copy(), T0.copy()
    moved[:3, 3] += [0.1, 0.0, 0.0]
    turned[:3, :3] = rot_z(0.5) @ T0[:3, :3]
    base, _ = _terms(loss, T0)
    a, _ = _terms(loss, moved)
    b, _ = _terms(loss, turned)
    assert float(base.path[0]) == pytest.approx(0.0, abs=1e-12)
    assert float(a.path[0]) == pytest.approx(CFG.optimize.w_translation * 0.01, rel=1e-6)
    assert float(b.path[0]) == pytest.approx(CFG.optimize.w_rotation * 2 * (1 - np.cos(0.5)), rel=1e-6)


def test_residual_jacobian_matches_finite_differences(pour_problem: PoseProblem) -> None:
    loss = TorchLoss(pour_problem)
    T = _meeting_pose(pour_problem)
    T[:3, :3] = rot_x(0.3) @ T[:3, :3]
    T[:3, 3] += [0.01, -0.02, -0.03]  # some points inside the cup's clearance, constraint off
    t, R = torch.as_tensor(T[None, :3, 3]), torch.as_tensor(T[None, :3, :3])
    res = residuals(loss, t, R)
    assert res.J is not None
    eps = 1e-6
    J = torch.zeros_like(res.J)
    for i in range(6):
        d = torch.zeros(1, 6, dtype=torch.float64)
        d[0, i] = eps
        hi = residuals(loss, t + d[:, :3], matrix_from_rotvec(d[:, 3:]) @ R, jacobian=False).r
        lo = residuals(loss, t - d[:, :3], matrix_from_rotvec(-d[:, 3:]) @ R, jacobian=False).r
        J[..., i] = (hi - lo) / (2 * eps)
    # rows at a kink of max(0, .) or a grid cell boundary differ; nearly all agree
    rows = (J - res.J).abs().amax(-1)[0] < 1e-3 * (1 + res.J.abs().amax(-1)[0])
    assert float(rows.double().mean()) > 0.97
    # the gradient of the total, |r|^2, agrees with autograd through the 6D parameterisation
    r6 = torch.tensor(sixd_from_matrix(T[None, :3, :3]), requires_grad=True)
    tt = t.clone().requires_grad_(True)
    loss(tt, matrix_from_6d(r6)).total.sum().backward()
    g_lm = 2 * (res.J[0].T @ res.r[0])[:3]
    assert torch.allclose(tt.grad[0], g_lm, rtol=1e-2, atol=1e-3)


def test_six_d_rotation_round_trips() -> None:
    R = rot_z(0.7) @ rot_x(2.1)
    back = matrix_from_6d(torch.as_tensor(sixd_from_matrix(R)[None]))[0].numpy()
    assert np.allclose(back, R, atol=1e-12)
