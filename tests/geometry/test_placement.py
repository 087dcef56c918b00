import numpy as np

from omnimanip_cli.artifacts.models import AngleTerm, Constraint, DistanceTerm, Primitive
from omnimanip_cli.geometry.constraints import evaluate
from omnimanip_cli.geometry.placement import place_active, place_gripper, rotation_for_angle
from omnimanip_cli.geometry.transforms import angle_between, pose, rot_z


def _pour(theta: float = 120.0) -> Constraint:
    return Constraint(
        id="c", stage_index=1, kind="point_to_point",
        active=Primitive(object="teapot", p=[0.09, 0.0, 0.1], v=[0, 0, 1]),
        passive=Primitive(object="cup", p=[0, 0, 0.07], v=[0, 0, 1]),
        distance=DistanceTerm(target=0.04, tolerance=0.01, along="passive_direction"),
        angle=AngleTerm(target_deg=theta, tolerance_deg=5))


def test_pouring_placement_meets_the_constraint_with_the_spout_lowest() -> None:
    T_cup = pose(None, (0.55, 0.0, 0.0))
    T_pot = pose(rot_z(0.7), (0.45, 0.2, 0.0))
    T = place_active(_pour(), T_cup, T_pot, prefer="point_low")
    err = evaluate(_pour(), T, T_cup)
    assert err.met and err.distance_m < 1e-9 and err.angle_deg < 1e-6
    spout = T[:3, :3] @ np.array([0.09, 0.0, 0.1]) + T[:3, 3]
    body = T[:3, :3] @ np.array([0.0, 0.0, 0.05]) + T[:3, 3]
    assert spout[2] < body[2], "the pot must tip towards its spout"
    np.testing.assert_allclose(spout, [0.55, 0.0, 0.11], atol=1e-9)


def test_insertion_rotates_a_lying_stick_upright_by_the_smallest_turn() -> None:
    c = Constraint(id="c", stage_index=1, kind="axis_alignment",
                   active=Primitive(object="pen", p=[-0.07, 0, 0.007], v=[1, 0, 0]),
                   passive=Primitive(object="holder", p=[0, 0, 0.09], v=[0, 0, 1]),
                   distance=DistanceTerm(target=-0.03, tolerance=0.01, along="passive_direction"),
                   angle=AngleTerm(target_deg=0.0, tolerance_deg=5))
    T_holder = pose(None, (0.5, 0.1, 0.0))
    T_pen = pose(rot_z(0.3), (0.4, -0.1, 0.0))
    T = place_active(c, T_holder, T_pen)
    assert evaluate(c, T, T_holder).met
    axis = T[:3, :3] @ np.array([1.0, 0, 0])
    assert np.degrees(angle_between(axis, [0, 0, 1])) < 1e-6
    # the smallest turn keeps the pen's y (across the barrel) horizontal
    assert abs((T[:3, :3] @ np.array([0, 1.0, 0]))[2]) < 1e-9


def test_rotation_for_angle_turns_towards_a_given_side_when_directions_are_parallel() -> None:
    R = rotation_for_angle(np.eye(3), np.array([0, 0, 1.0]), np.array([0, 0, 1.0]), np.radians(90),
                           tilt_towards=np.array([0, 1.0, 0]))
    np.testing.assert_allclose(R @ np.array([0, 0, 1.0]), [0, 1, 0], atol=1e-9)


def test_grasp_placement_puts_the_tcp_on_the_point_approaching_along_the_direction() -> None:
    c = Constraint(id="g", stage_index=0, kind="grasp", active=Primitive(object=None, p=[0, 0, 0], v=[0, 0, 1]),
                   passive=Primitive(object="cup", p=[0, 0, 0.05], v=[0, 0, -1]),
                   distance=DistanceTerm(target=0.0, tolerance=0.01), angle=AngleTerm(target_deg=0, tolerance_deg=30))
    T_cup = pose(rot_z(0.4), (0.5, 0.0, 0.0))
    T = place_gripper(c, T_cup, yaw=0.3)
    np.testing.assert_allclose(T[:3, 3], [0.5, 0, 0.05], atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)
    assert abs(np.linalg.det(T[:3, :3]) - 1) < 1e-9 and evaluate(c, T, T_cup).met
