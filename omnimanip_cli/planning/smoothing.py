"""Smoothing a TCP path's positions with a QP (cvxpy + Clarabel): minimum acceleration along the path, both
ends fixed, each point within its tolerance of the reference, inside the workspace box, and on the free side
of linearised keep-out half-spaces n . x >= b (one per point and nearby obstacle). A reference point closer
than a half-space wants is pushed out as far as its tolerance allows, never closer than it was."""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from omnimanip_cli.errors import StageFailed


@dataclass(frozen=True)
class HalfSpaces:
    index: np.ndarray  # (M,) point each half-space applies to
    normal: np.ndarray  # (M, 3)
    offset: np.ndarray  # (M,) n . x >= offset

    @staticmethod
    def none() -> HalfSpaces:
        return HalfSpaces(np.zeros(0, int), np.zeros((0, 3)), np.zeros(0))


def smooth_positions(reference: np.ndarray, tolerance: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                     keepout: HalfSpaces, closeness: float = 1e-3) -> np.ndarray:
    """The smoothed positions (N, 3). ``tolerance`` (N,) bounds each coordinate's change (0 pins a point);
    bounds and half-spaces are relaxed where the reference itself breaks them, so the QP stays feasible."""
    ref = np.asarray(reference, float)
    n = len(ref)
    if n < 3:
        return ref.copy()
    lo = np.minimum(np.asarray(lower, float)[None].repeat(n, 0), ref)
    hi = np.maximum(np.asarray(upper, float)[None].repeat(n, 0), ref)
    tol = np.asarray(tolerance, float).copy()
    tol[[0, -1]] = 0.0
    x = cp.Variable((n, 3))
    acc = x[2:] - 2 * x[1:-1] + x[:-2]
    cost = cp.sum_squares(acc) + closeness * cp.sum_squares(x - ref) * (1.0 / n)
    cons = [x >= np.maximum(lo, ref - tol[:, None]), x <= np.minimum(hi, ref + tol[:, None])]
    if len(keepout.index):
        idx, N = keepout.index, keepout.normal
        # a reference point too close moves out only as far as its tolerance box lets it (n . d <= tol for
        # any unit n inside a box of half-width tol, so 0.9 tol is always within reach)
        b = np.minimum(keepout.offset, np.einsum("ij,ij->i", N, ref[idx]) + 0.9 * tol[idx])
        cons.append(cp.sum(cp.multiply(N, x[idx, :]), axis=1) >= b)
    problem = cp.Problem(cp.Minimize(cost), cons)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.SolverError as e:
        raise StageFailed(f"trajectory QP: Clarabel failed ({e})") from e
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
        raise StageFailed(f"trajectory QP: {problem.status}")
    out = np.asarray(x.value)
    out[0], out[-1] = ref[0], ref[-1]
    return out
