"""Seeded placement of objects on the table: positions and yaw in the reachable workspace."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.sim.errors import SimError

# Region where a top-down grasp of the Panda works well (table top is z = 0, robot base at origin).
WORKSPACE_X = (0.38, 0.66)
WORKSPACE_Y = (-0.26, 0.26)
SCALE_JITTER = 0.15


@dataclass(frozen=True)
class Placement:
    x: float
    y: float
    yaw: float

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])


def sample_scale(rng: np.random.Generator, jitter: float = SCALE_JITTER) -> float:
    """Object scale factor uniform in [1 - jitter, 1 + jitter]."""
    return float(rng.uniform(1.0 - jitter, 1.0 + jitter))


def sample_yaw(rng: np.random.Generator, low: float = -np.pi, high: float = np.pi) -> float:
    return float(rng.uniform(low, high))


class Layout:
    """Rejection sampler of non-overlapping discs on the table.

    Each object is approximated by a footprint radius; ``place`` draws a centre at least
    ``r_a + r_b + gap`` from everything placed before. Place task objects first, distractors after.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        x_range: tuple[float, float] = WORKSPACE_X,
        y_range: tuple[float, float] = WORKSPACE_Y,
        gap: float = 0.03,
    ) -> None:
        self.rng = rng
        self.x_range, self.y_range, self.gap = x_range, y_range, gap
        self.placed: list[tuple[np.ndarray, float]] = []

    def free(self, xy: np.ndarray, radius: float) -> bool:
        return all(np.linalg.norm(xy - c) >= radius + r + self.gap for c, r in self.placed)

    def reserve(self, xy: np.ndarray | tuple[float, float], radius: float) -> None:
        """Mark a disc as occupied without sampling (e.g. a fixed cabinet or the robot's reach path)."""
        self.placed.append((np.asarray(xy, dtype=float), float(radius)))

    def place(
        self,
        radius: float,
        yaw: tuple[float, float] = (-np.pi, np.pi),
        x_range: tuple[float, float] | None = None,
        y_range: tuple[float, float] | None = None,
        tries: int = 500,
    ) -> Placement:
        xr, yr = x_range or self.x_range, y_range or self.y_range
        for _ in range(tries):
            xy = np.array([self.rng.uniform(*xr), self.rng.uniform(*yr)])
            if self.free(xy, radius):
                self.placed.append((xy, radius))
                return Placement(float(xy[0]), float(xy[1]), float(self.rng.uniform(*yaw)))
        raise SimError(f"layout: no free spot for an object of radius {radius:.3f} m after {tries} tries")
