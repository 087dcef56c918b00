import numpy as np

from omnimanip_cli.artifacts.models import AngleTerm, Constraint, DistanceTerm, Primitive
from omnimanip_cli.geometry.constraints import describe, evaluate
from omnimanip_cli.geometry.transforms import pose, rot_x


def _pour(along: str = "passive_direction") -> Constraint:
    return Constraint(
        id="c0", stage_index=1, kind="point_to_point",
        active=Primitive(object="teapot", point="teapot/tip", direction="teapot/+z", p=[0.1, 0, 0.1], v=[0, 0, 1]),
        passive=Primitive(object="cup", point="cup/opening_center", direction="cup/+z", p=[0, 0, 0.08],
                          v=[0, 0, 1]),
        distance=DistanceTerm(target=0.04, tolerance=0.01, along=along),
        angle=AngleTerm(target_deg=110, tolerance_deg=10))


def test_a_constraint_met_exactly_has_zero_error() -> None:
    c = _pour()
    T_cup = pose(None, (0.5, 0.0, 0.0))
    R = rot_x(np.radians(110))
    tip_goal = np.array([0.5, 0.0, 0.08 + 0.04])
    T_pot = pose(R, tip_goal - R @ np.array([0.1, 0, 0.1]))
    err = evaluate(c, T_pot, T_cup)
    assert err.met and err.distance_m < 1e-9 and err.angle_deg < 1e-6


def test_errors_grow_with_offset_and_tilt() -> None:
    c = _pour()
    T_cup = pose(None, (0.5, 0.0, 0.0))
    T_pot = pose(None, (0.5 - 0.1, 0.03, 0.02))  # upright, tip 3 cm off sideways at the goal height
    err = evaluate(c, T_pot, T_cup)
    assert not err.met
    assert abs(err.distance_m - 0.03) < 1e-9 and abs(err.angle_deg - 110) < 1e-6


def test_euclidean_distance_ignores_direction() -> None:
    c = _pour(along="distance")
    T_cup = pose(None, (0.5, 0.0, 0.0))
    T_pot = pose(None, (0.5 - 0.1 + 0.04, 0.0, -0.02))  # tip 4 cm beside the opening centre
    assert evaluate(c, T_pot, T_cup).distance_m < 1e-9


def test_describe_names_points_and_terms() -> None:
    text = describe(_pour())
    assert "teapot/tip" in text and "cup/opening_center" in text and "110" in text
