"""Shared pieces of the insertion tasks (insert_pen, insert_flower): axis geometry and the oracle.

A long object (pen, flower stem) lies on the table. The oracle grasps it top-down with the fingers
closing across its axis, lifts it level above every object, carries it over the container, turns the
hand 90 degrees about the finger axis so the object hangs vertically (the approach axis ends
horizontal), lowers its lower end to just above the container floor and lets go. Every target is
recomputed from the object's actual pose in the hand, so slip in the grasp does not accumulate. The
motions are the core's (``sim/motions.py``); container membership is ``objects.point_in_open_cylinder``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from omnimanip_cli.sim import motions

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

RELEASE_ABOVE_FLOOR = 0.012  # the hanging end's height above the container floor at release


def axis_tilt(lower: np.ndarray, upper: np.ndarray) -> float:
    """Angle (rad) between the line lower -> upper and world +z."""
    a = np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float)
    return float(np.arccos(np.clip(a[2] / max(np.linalg.norm(a), 1e-12), -1.0, 1.0)))


def lower_end(state: SimState | GroundTruth, obj: str, end_a: str, end_b: str) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of an object's two axis-end sites, by world height."""
    a, b = state.part_position(obj, end_a), state.part_position(obj, end_b)
    return (a, b) if a[2] <= b[2] else (b, a)


def insert_hanging(
    env: SimEnvironment, gt: GroundTruth, obj: str, grasp_part: str, hanging_end: str, other_end: str,
    container: str,
) -> None:
    """The insertion oracle: grasp ``obj`` at ``grasp_part``, carry it level above every other object,
    hang ``hanging_end`` down over ``container`` (sites ``rim``, ``bottom``) and lower it in."""
    floor = gt.part_position(container, "bottom")
    motions.grasp_lying(env, gt, obj, grasp_part, hanging_end)
    reach = float(np.linalg.norm(gt.part_position(obj, hanging_end) - gt.part_position(obj, grasp_part)))
    tallest = max(o.extents[2] for o in gt.scene.objects if o.name != obj)
    # carried level above everything, then turned over the container: the swinging end clears the
    # rim and any neighbour of the container
    carry_z = max(tallest + 0.11, gt.part_position(container, "rim")[2] + 0.03 + reach)
    motions.hang_vertical(env, gt, obj, hanging_end, other_end, floor, carry_z,
                          lowest_z=floor[2] + RELEASE_ABOVE_FLOOR + reach)
    motions.lower_into(env, gt, obj, hanging_end, floor, release_above=RELEASE_ABOVE_FLOOR)
