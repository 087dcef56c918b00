"""How a held object moved in the hand: slide at the gripped point, swing about the closing axis, the rest."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.environment.hand import grasp_change
from omnimanip_cli.geometry.transforms import axis_angle, pose, rotate_about_line

# a teapot held by its handle: the pot's origin 9 cm from the TCP, beside and below it
GRASP = pose(axis_angle(np.array([0.0, 0.0, 1.0]), 0.4), [0.09, 0.01, 0.03])


def test_a_swing_about_the_closing_axis_at_the_pads_is_a_swing_only() -> None:
    swung = rotate_about_line(GRASP, np.zeros(3), np.array([0.0, 1.0, 0.0]), np.radians(40))
    slide, swing, turn = grasp_change(swung, GRASP)
    assert slide < 1e-9 and swing == pytest.approx(40.0) and turn < 1e-6
    # its origin moved 6 cm: the old measure (the origin's shift) called this a tracking error
    assert np.linalg.norm(swung[:3, 3] - GRASP[:3, 3]) > 0.06


def test_a_turn_about_another_axis_and_a_slide_are_told_apart() -> None:
    turned = rotate_about_line(GRASP, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.radians(25))
    slide, swing, turn = grasp_change(turned, GRASP)
    assert slide < 1e-9 and swing < 1e-6 and turn == pytest.approx(25.0)
    slid = GRASP.copy()
    slid[:3, 3] += [0.0, 0.0, 0.015]  # slid 1.5 cm out along the approach axis
    slide, swing, turn = grasp_change(slid, GRASP)
    assert slide == pytest.approx(0.015) and swing < 1e-6 and turn < 1e-6


def test_both_rotations_at_once_split_into_swing_and_turn() -> None:
    R = axis_angle(np.array([1.0, 0.0, 0.0]), np.radians(10)) @ axis_angle(np.array([0.0, 1.0, 0.0]), np.radians(35))
    moved = pose(R @ GRASP[:3, :3], R @ GRASP[:3, 3])
    slide, swing, turn = grasp_change(moved, GRASP)
    assert slide < 1e-9 and swing == pytest.approx(35.0, abs=1.0) and turn == pytest.approx(10.0, abs=1.0)
