"""The losses of the end-effector pose problem, P* = argmin L_C + L_collision + L_path (paper Sec. 3.3), in torch.

The pose P is the TCP's; the active object follows it through the grasp, Phi(P) = P @ T_tcp_object (the
identity for the gripper itself). Terms, batched over starts (leading dimension B):
- L_C: the constraint's distance and angle errors (geometry/constraints.py's definitions), each squared over
  its tolerance, so a term under 1 is within tolerance and a constraint met exactly costs 0;
- L_collision: sum over points of the held object and the hand of max(0, d_min - d)^2 (m^2), d the signed
  distance to every other perceived object (SDF grids) and to the table;
- L_path: lambda1 |t - t0|^2 + lambda2 (3 - trace(R0^T R)) from the current TCP pose.
The same terms are also a residual vector r with total = |r|^2 and its Jacobian in the pose's tangent space
(t + dt, exp([dw]x) R), for the Levenberg-Marquardt solver: the terms are sums of squares by construction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.geometry.transforms import apply
from omnimanip_cli.planning.config import OptimizerParams
from omnimanip_cli.planning.scene import SceneObject, Table

EPS = 1e-12


@dataclass
class Obstacle:
    """A perceived object the pose must keep clear of, with the margin per point set (held, hand)."""

    body: SceneObject
    held_margin: float
    hand_margin: float


@dataclass
class PoseProblem:
    constraint: Constraint
    T_world_passive: np.ndarray  # pose of the passive primitive's frame (object canonical frame)
    T_tcp_active: np.ndarray  # the active object in the TCP frame (identity: the gripper is active)
    held_points: np.ndarray  # (K1, 3) held object's surface points, its own frame (empty: nothing held)
    hand_points: np.ndarray  # (K2, 3) TCP frame
    obstacles: list[Obstacle]
    table: Table | None
    table_margin: float
    T_current: np.ndarray  # the TCP pose the stage starts from (L_path)
    params: OptimizerParams
    collision_tolerance: float = 0.004
    info: dict[str, str] = field(default_factory=dict)


@dataclass
class LossTerms:
    total: torch.Tensor  # (B,)
    constraint: torch.Tensor
    distance: torch.Tensor  # squared normalised distance error (0 when no term)
    angle: torch.Tensor
    collision: torch.Tensor
    path: torch.Tensor
    distance_m: torch.Tensor  # raw errors
    angle_deg: torch.Tensor
    depth: torch.Tensor  # deepest point inside its margin (m, >= 0)


class TorchLoss:
    """PoseProblem compiled to tensors; ``__call__(t, R)`` evaluates every term for a batch of TCP poses."""

    def __init__(self, problem: PoseProblem) -> None:
        self.problem = problem
        f = torch.float64
        c = problem.constraint
        T_ta = np.asarray(problem.T_tcp_active, float)
        self.p_tcp = torch.as_tensor(apply(T_ta, np.asarray(c.active.p, float)), dtype=f)
        self.v_tcp = torch.as_tensor(T_ta[:3, :3] @ np.asarray(c.active.v, float), dtype=f)
        Tp = np.asarray(problem.T_world_passive, float)
        self.p_pass = torch.as_tensor(apply(Tp, np.asarray(c.passive.p, float)), dtype=f)
        v = Tp[:3, :3] @ np.asarray(c.passive.v, float)
        self.v_pass = torch.as_tensor(v / np.linalg.norm(v), dtype=f)
        self.dist = c.distance
        self.ang = c.angle
        held = apply(T_ta, problem.held_points) if len(problem.held_points) else np.zeros((0, 3))
        self.points = torch.as_tensor(np.concatenate([held, problem.hand_points]), dtype=f)  # TCP frame
        self.n_held = len(held)
        self.obstacles = []
        for ob in problem.obstacles:
            margins = np.concatenate([np.full(self.n_held, ob.held_margin), np.full(len(problem.hand_points),
                                                                                    ob.hand_margin)])
            T = ob.body.T_world_canon
            self.obstacles.append((ob.body.sdf, torch.as_tensor(T[:3, :3], dtype=f),
                                   torch.as_tensor(T[:3, 3], dtype=f), torch.as_tensor(margins, dtype=f)))
        self.table = None
        if problem.table is not None:
            self.table = (torch.as_tensor(problem.table.normal, dtype=f), float(problem.table.offset),
                          float(problem.table_margin))
        T0 = np.asarray(problem.T_current, float)
        self.t0 = torch.as_tensor(T0[:3, 3], dtype=f)
        self.R0 = torch.as_tensor(T0[:3, :3], dtype=f)
        self.w = problem.params

    @classmethod
    def of_constraint(cls, constraint: Constraint, T_tcp_active: np.ndarray, T_world_passive: np.ndarray,
                      params: OptimizerParams) -> TorchLoss:
        """L_C alone (no collision points, no table), e.g. to test many grasp poses against a constraint."""
        return cls(PoseProblem(constraint, T_world_passive, T_tcp_active, np.zeros((0, 3)), np.zeros((0, 3)), [],
                               None, 0.0, np.eye(4), params))

    def errors(self, T_world_tcp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance error (m), angle error (deg) and whether the constraint holds, for poses (N, 4, 4)."""
        T = torch.as_tensor(np.asarray(T_world_tcp, float))
        terms = residuals(self, T[:, :3, 3], T[:, :3, :3], jacobian=False).terms
        c = self.problem.constraint
        d, a = terms.distance_m.numpy(), terms.angle_deg.numpy()
        met = np.ones(len(d), bool)
        if c.distance is not None:
            met &= d <= c.distance.tolerance
        if c.angle is not None:
            met &= a <= c.angle.tolerance_deg
        return d, a, met

    def __call__(self, t: torch.Tensor, R: torch.Tensor) -> LossTerms:
        w = self.w
        B = t.shape[0]
        zero = torch.zeros(B, dtype=t.dtype)
        p_a = (R @ self.p_tcp) + t
        v_a = R @ self.v_tcp
        d_sq, d_m = zero, zero
        if self.dist is not None:
            if self.dist.along == "passive_direction":
                diff = p_a - (self.p_pass + self.dist.target * self.v_pass)
                err_sq = (diff * diff).sum(-1)
                d_m = torch.sqrt(err_sq + EPS)
            else:
                diff = p_a - self.p_pass
                d_m = torch.abs(torch.sqrt((diff * diff).sum(-1) + EPS) - self.dist.target)
                err_sq = d_m * d_m
            d_sq = err_sq / self.dist.tolerance ** 2
        a_sq, a_deg = zero, zero
        if self.ang is not None:
            cos = (v_a * self.v_pass).sum(-1)
            cr = torch.cross(v_a, self.v_pass.expand_as(v_a), dim=-1)
            sin = torch.sqrt((cr * cr).sum(-1) + EPS)
            err = torch.atan2(sin, cos) - np.radians(self.ang.target_deg)
            a_sq = err * err / np.radians(self.ang.tolerance_deg) ** 2
            a_deg = torch.rad2deg(torch.abs(err))
        constraint = d_sq + a_sq
        world = self.points @ R.transpose(-1, -2) + t[:, None, :]  # (B, K, 3)
        collision, depth = zero, zero
        for sdf, Ro, to, margins in self.obstacles:
            d = sdf.query_torch((world - to) @ Ro)
            short = torch.relu(margins - d)
            collision = collision + (short * short).sum(-1)
            depth = torch.maximum(depth, short.max(-1).values)
        if self.table is not None:
            n, off, margin = self.table
            short = torch.relu(margin - (world @ n + off))
            collision = collision + (short * short).sum(-1)
            depth = torch.maximum(depth, short.max(-1).values)
        dt = t - self.t0
        trace = (self.R0 * R).sum((-1, -2))
        path = w.w_translation * (dt * dt).sum(-1) + w.w_rotation * (3.0 - trace)
        total = w.w_constraint * constraint + w.w_collision * collision + path
        return LossTerms(total, constraint, d_sq, a_sq, collision, path, d_m, a_deg, depth)


@dataclass
class Residuals:
    r: torch.Tensor  # (B, M)
    J: torch.Tensor | None  # (B, M, 6): d r / d (dt, dw)
    terms: LossTerms


def _point_rows(g: torch.Tensor, offset: torch.Tensor) -> torch.Tensor:
    """Jacobian rows of s(x) for x = R q + t, given ds/dx = g (..., 3) and offset = R q: [g, offset x g]."""
    return torch.cat([g, torch.cross(offset, g, dim=-1)], dim=-1)


def residuals(loss: TorchLoss, t: torch.Tensor, R: torch.Tensor, jacobian: bool = True) -> Residuals:
    """The residual vector of ``loss`` (total = sum r^2) and, optionally, its Jacobian."""
    w = loss.w
    B = t.shape[0]
    dtype = t.dtype
    zero = torch.zeros(B, dtype=dtype)
    sc = float(np.sqrt(w.w_constraint))
    rs: list[torch.Tensor] = []
    Js: list[torch.Tensor] = []
    Rp = R @ loss.p_tcp  # (B, 3) active point offset from the TCP
    p_a = Rp + t
    v_a = R @ loss.v_tcp
    d_sq, d_m = zero, zero
    if loss.dist is not None:
        s = sc / loss.dist.tolerance
        if loss.dist.along == "passive_direction":
            diff = p_a - (loss.p_pass + loss.dist.target * loss.v_pass)
            rs.append(s * diff)
            d_sq = (diff * diff).sum(-1) / loss.dist.tolerance ** 2
            d_m = torch.sqrt((diff * diff).sum(-1) + EPS)
            if jacobian:
                eye = torch.eye(3, dtype=dtype).expand(B, 3, 3)
                Js.append(s * _point_rows(eye, Rp[:, None, :].expand(B, 3, 3)))
        else:
            diff = p_a - loss.p_pass
            n = torch.sqrt((diff * diff).sum(-1) + EPS)
            e = n - loss.dist.target
            rs.append((s * e)[:, None])
            d_sq, d_m = (e / loss.dist.tolerance) ** 2, torch.abs(e)
            if jacobian:
                Js.append(s * _point_rows(diff / n[:, None], Rp)[:, None, :])
    a_sq, a_deg = zero, zero
    if loss.ang is not None:
        s = sc / np.radians(loss.ang.tolerance_deg)
        vp = loss.v_pass.expand_as(v_a)
        cos = (v_a * vp).sum(-1)
        cr = torch.cross(v_a, vp, dim=-1)
        sin = torch.sqrt((cr * cr).sum(-1) + EPS)
        e = torch.atan2(sin, cos) - np.radians(loss.ang.target_deg)
        rs.append((s * e)[:, None])
        a_sq, a_deg = (e / np.radians(loss.ang.tolerance_deg)) ** 2, torch.rad2deg(torch.abs(e))
        if jacobian:
            axis = cr / sin[:, None]
            # aligned or opposite: any axis perpendicular to v_a turns it
            perp = torch.cross(v_a, torch.tensor([0.577, 0.577, 0.577], dtype=dtype).expand_as(v_a), dim=-1)
            perp = perp / torch.linalg.norm(perp, dim=-1, keepdim=True)
            axis = torch.where((sin < 1e-6)[:, None], perp, axis)
            Js.append(s * torch.cat([torch.zeros_like(axis), -axis], dim=-1)[:, None, :])
    constraint = d_sq + a_sq
    offsets = loss.points @ R.transpose(-1, -2)  # (B, K, 3)
    world = offsets + t[:, None, :]
    scol = float(np.sqrt(w.w_collision))
    collision, depth = zero, zero
    for sdf, Ro, to, margins in loss.obstacles:
        d, g_local = sdf.query_torch((world - to) @ Ro, gradient=True)
        short = torch.relu(margins - d)
        rs.append(scol * short)
        collision = collision + (short * short).sum(-1)
        depth = torch.maximum(depth, short.max(-1).values)
        if jacobian:
            g = g_local @ Ro.T
            active = (short > 0).to(dtype)[..., None]
            Js.append(-scol * active * _point_rows(g, offsets))
    if loss.table is not None:
        n, off, margin = loss.table
        short = torch.relu(margin - (world @ n + off))
        rs.append(scol * short)
        collision = collision + (short * short).sum(-1)
        depth = torch.maximum(depth, short.max(-1).values)
        if jacobian:
            active = (short > 0).to(dtype)[..., None]
            Js.append(-scol * active * _point_rows(n.expand_as(world), offsets))
    st, sr = float(np.sqrt(w.w_translation)), float(np.sqrt(w.w_rotation / 2.0))
    dt_ = t - loss.t0
    rs.append(st * dt_)
    dR = R - loss.R0
    rs.append(sr * dR.reshape(B, 9))
    if jacobian:
        eye = torch.eye(3, dtype=dtype).expand(B, 3, 3)
        Js.append(st * torch.cat([eye, torch.zeros_like(eye)], dim=-1))
        # d R / d w_i = [e_i]x R, flattened row-major: column i of the (9, 3) block
        cols = [torch.cross(torch.eye(3, dtype=dtype)[i].expand(B, 3)[:, :, None].expand(B, 3, 3), R, dim=1)
                for i in range(3)]
        rot = torch.stack([c.reshape(B, 9) for c in cols], dim=-1)
        Js.append(sr * torch.cat([torch.zeros(B, 9, 3, dtype=dtype), rot], dim=-1))
    path = (dt_ * dt_).sum(-1) * w.w_translation + w.w_rotation * (3.0 - (loss.R0 * R).sum((-1, -2)))
    total = w.w_constraint * constraint + w.w_collision * collision + path
    terms = LossTerms(total, constraint, d_sq, a_sq, collision, path, d_m, a_deg, depth)
    r = torch.cat(rs, dim=-1)
    J = torch.cat(Js, dim=1) if jacobian else None
    return Residuals(r, J, terms)
