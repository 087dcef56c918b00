"""The ICP tracker recovers known displacements of meshes seen by ray-cast depth cameras."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from omnimanip_cli.environment.config import TrackingConfig
from omnimanip_cli.geometry.transforms import axis_angle, pose, rotation_angle
from omnimanip_cli.perception.tracking import ExclusionBox, PoseTracker, box_pixels, image_strides, object_model
from tests.raycast import render


def mug() -> trimesh.Trimesh:
    """A cup-like body with a handle on +x (no rotational symmetry), bottom centre at the origin."""
    body = trimesh.creation.cylinder(radius=0.035, height=0.09, sections=96)
    body.apply_translation([0, 0, 0.045])
    handle = trimesh.creation.box(extents=[0.03, 0.012, 0.05])
    handle.apply_translation([0.048, 0, 0.05])
    return trimesh.util.concatenate([body, handle])


def block() -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=[0.10, 0.06, 0.04])
    box.apply_translation([0, 0, 0.02])
    return box


EYES = [np.array([1.2, 0.3, 0.6]), np.array([0.3, 0.5, 0.5])]  # the second one sees the handle side-on
PLANE = (np.array([0.0, 0.0, 1.0]), 0.0)


def errors(T_est: np.ndarray, T_true: np.ndarray) -> tuple[float, float]:
    return (float(np.linalg.norm(T_est[:3, 3] - T_true[:3, 3])) * 1000,
            float(np.degrees(rotation_angle(T_est[:3, :3], T_true[:3, :3]))))


@pytest.mark.parametrize("shift, yaw_deg", [((0.02, 0.0), 0.0), ((-0.01, 0.015), 8.0), ((0.0, -0.03), -6.0)])
def test_tracker_recovers_a_small_displacement(shift: tuple[float, float], yaw_deg: float) -> None:
    mesh = mug()
    T0 = pose(axis_angle([0, 0, 1], 0.4), [0.5, 0.0, 0.0])
    T1 = pose(axis_angle([0, 0, 1], 0.4 + np.radians(yaw_deg)), [0.5 + shift[0], shift[1], 0.0])
    tracker = PoseTracker({"mug": object_model("mug", mesh.vertices, mesh.faces)}, {"mug": T0},
                          TrackingConfig(), plane=PLANE)
    tracker.update(render("track", [(mesh, T0)], EYES))  # the first update anchors (nothing moved yet)
    result = tracker.update(render("track", [(mesh, T1)], EYES))["mug"]
    assert result.seen
    dt, dr = errors(result.pose, T1)
    assert dt < 5.0 and dr < 3.0, (dt, dr)


def test_tracker_finds_an_object_pushed_5_cm_between_updates() -> None:
    """A jump larger than the crop margin: the recovery search around the last pose finds it; scored at the
    pose it left too (``score_at``), that pose explains the points it now has poorly, and a fit that stayed
    put is not scored again."""
    mesh = block()
    T0 = pose(axis_angle([0, 0, 1], 0.2), [0.5, 0.0, 0.0])
    T1 = pose(axis_angle([0, 0, 1], 0.2), [0.5, 0.05, 0.0])
    model = object_model("block", mesh.vertices, mesh.faces)
    tracker = PoseTracker({"block": model}, {"block": T0}, TrackingConfig(), plane=PLANE)
    tracker.update(render("track", [(mesh, T0)], EYES))
    still = tracker.update(render("track", [(mesh, T0)], EYES), score_at={"block": T0})["block"]
    assert still.reference_fitness is None
    result = tracker.update(render("track", [(mesh, T1)], EYES), score_at={"block": T0})["block"]
    dt, dr = errors(result.pose, T1)
    assert result.seen and dt < 5.0 and dr < 3.0, (dt, dr, result)
    assert result.reference_fitness is not None and result.reference_fitness < result.fitness - 0.3, result


def test_a_neighbour_does_not_pull_the_tracked_object() -> None:
    cup, other = mug(), block()
    T_cup = pose(np.eye(3), [0.5, 0.0, 0.0])
    T_block = pose(np.eye(3), [0.5, 0.09, 0.0])
    T_cup_moved = pose(axis_angle([0, 0, 1], np.radians(4)), [0.505, 0.012, 0.0])
    models = {"cup": object_model("cup", cup.vertices, cup.faces),
              "block": object_model("block", other.vertices, other.faces)}
    tracker = PoseTracker(models, {"cup": T_cup, "block": T_block}, TrackingConfig(), plane=PLANE)
    tracker.update(render("track", [(cup, T_cup), (other, T_block)], EYES))
    results = tracker.update(render("track", [(cup, T_cup_moved), (other, T_block)], EYES))
    assert errors(results["cup"].pose, T_cup_moved)[0] < 5.0
    assert errors(results["block"].pose, T_block)[0] < 3.0


def test_an_unseen_object_keeps_its_prediction_and_says_so() -> None:
    mesh = mug()
    T0 = pose(np.eye(3), [0.5, 0.0, 0.0])
    tracker = PoseTracker({"mug": object_model("mug", mesh.vertices, mesh.faces)}, {"mug": T0},
                          TrackingConfig(), plane=PLANE)
    hide = ExclusionBox(pose(np.eye(3), [0.5, 0.0, 0.05]), np.array([0.2, 0.2, 0.2]))
    result = tracker.update(render("track", [(mesh, T0)], EYES), exclude=[hide])["mug"]
    assert not result.seen and np.allclose(result.pose, T0)


def test_a_hidden_object_is_not_found_again_on_an_untracked_look_alike() -> None:
    # a holder hidden (by the hand over it) next to a can of its shape 8 cm away that nothing tracks
    holder = trimesh.creation.cylinder(radius=0.02, height=0.08, sections=48)
    holder.apply_translation([0, 0, 0.04])
    T_holder, T_can = pose(np.eye(3), [0.5, 0.0, 0.0]), pose(np.eye(3), [0.5, 0.08, 0.0])
    model = object_model("holder", holder.vertices, holder.faces)
    hide = ExclusionBox(pose(np.eye(3), [0.5, 0.0, 0.05]), np.array([0.035, 0.035, 0.1]))
    can_box = ExclusionBox(pose(np.eye(3), [0.5, 0.08, 0.04]), np.array([0.03, 0.03, 0.05]))
    scene = [(holder, T_holder), (holder, T_can)]
    for others, found_on_can in (([], True), ([can_box], False)):
        tracker = PoseTracker({"holder": model}, {"holder": T_holder}, TrackingConfig(), plane=PLANE, others=others)
        tracker.update(render("track", scene, EYES))
        result = tracker.update(render("track", scene, EYES), exclude=[hide])["holder"]
        on_can = result.seen and errors(result.pose, T_can)[0] < 10.0
        assert on_can == found_on_can, (others, result)
        if not found_on_can:
            assert np.allclose(result.pose, T_holder)


def yaw_deg(T: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(T[1, 0], T[0, 0])))


@pytest.mark.parametrize("symmetry", ["rotational", "none"])
def test_a_body_of_revolution_keeps_its_predicted_yaw(symmetry: str) -> None:
    """A 12-sided prism turned by 12 degrees: its facets show the turn, which ICP follows, but a body the
    pipeline calls rotational keeps the prior's rotation about its axis (only its position follows)."""
    prism = trimesh.creation.cylinder(radius=0.035, height=0.1, sections=12)
    prism.apply_translation([0, 0, 0.05])
    T0 = pose(np.eye(3), [0.5, 0.0, 0.0])
    T1 = pose(axis_angle([0, 0, 1], np.radians(12)), [0.51, 0.01, 0.0])
    tracker = PoseTracker({"can": object_model("can", prism.vertices, prism.faces, symmetry)}, {"can": T0},
                          TrackingConfig(), plane=PLANE)
    tracker.update(render("track", [(prism, T0)], EYES))
    result = tracker.update(render("track", [(prism, T1)], EYES))["can"]
    assert errors(result.pose, T1)[0] < 5.0
    expected = 0.0 if symmetry == "rotational" else 12.0
    assert abs(yaw_deg(result.pose) - expected) < 2.0, yaw_deg(result.pose)


def test_an_imperfect_mesh_reads_the_perceived_pose_until_the_object_moves() -> None:
    """The model is 4 mm off the true surface (a reconstruction's bias): the first fit anchors it."""
    mesh = block()
    model_mesh = block()
    model_mesh.apply_translation([0.004, -0.003, 0.0])
    T0 = pose(axis_angle([0, 0, 1], 0.3), [0.5, 0.0, 0.0])
    T1 = pose(axis_angle([0, 0, 1], 0.3 + np.radians(5)), [0.52, 0.01, 0.0])
    tracker = PoseTracker({"b": object_model("b", model_mesh.vertices, model_mesh.faces)}, {"b": T0},
                          TrackingConfig(), plane=PLANE)
    still = tracker.update(render("track", [(mesh, T0)], EYES))["b"]
    assert np.allclose(still.pose, T0, atol=1e-9)
    again = tracker.update(render("track", [(mesh, T0)], EYES))["b"]
    assert errors(again.pose, T0)[0] < 1.0 and errors(again.pose, T0)[1] < 0.5
    moved = tracker.update(render("track", [(mesh, T1)], EYES))["b"]
    dt, dr = errors(moved.pose, T1)
    assert dt < 5.0 and dr < 3.0, (dt, dr)


def test_a_held_object_is_tracked_in_6d_a_resting_one_on_the_plane() -> None:
    mesh = block()
    T0 = pose(np.eye(3), [0.5, 0.0, 0.0])
    T1 = pose(axis_angle([1, 0, 0], np.radians(4)), [0.5, 0.01, 0.03])  # lifted and tilted
    for held in (set(), {"b"}):
        tracker = PoseTracker({"b": object_model("b", mesh.vertices, mesh.faces)}, {"b": T0}, TrackingConfig(),
                              plane=PLANE)
        tracker.update(render("track", [(mesh, T0)], EYES))
        r = tracker.update(render("track", [(mesh, T1)], EYES), predicted={"b": pose(np.eye(3), [0.5, 0.0, 0.03])},
                           held=held)["b"]
        if held:
            dt, dr = errors(r.pose, T1)
            assert dt < 5.0 and dr < 3.0, (dt, dr)
        else:  # on the plane: the height and tilt stay as predicted
            assert abs(r.pose[2, 3] - 0.03) < 1e-9 and np.allclose(r.pose[:3, 2], [0, 0, 1], atol=1e-9)


def test_a_held_objects_result_says_how_well_the_prediction_fits() -> None:
    # held and seen where predicted: the prediction fits as well as the fit; slipped 1.5 cm in the hand: it does not
    mesh = block()
    T0 = pose(np.eye(3), [0.5, 0.0, 0.05])
    slipped = pose(np.eye(3), [0.5, 0.015, 0.05])
    for T_true, slip in ((T0, False), (slipped, True)):
        tracker = PoseTracker({"b": object_model("b", mesh.vertices, mesh.faces)}, {"b": T0}, TrackingConfig(),
                              plane=PLANE)
        tracker.update(render("track", [(mesh, T0)], EYES), held={"b"})
        r = tracker.update(render("track", [(mesh, T_true)], EYES), predicted={"b": T0}, held={"b"},
                           score_prediction=True)["b"]
        assert r.seen and r.prior_fitness is not None
        gain = r.fitness - r.prior_fitness
        assert (gain > 0.3) if slip else (abs(gain) < 0.05), (slip, r.fitness, r.prior_fitness)


def test_icp_conditioning_is_low_for_a_surface_of_revolution_and_broken_by_a_handle() -> None:
    import trimesh

    from omnimanip_cli.perception.synthetic import box, cylinder
    from omnimanip_cli.perception.tracking import icp_conditioning, object_model

    handle = box(0.015, 0.02, 0.07)
    handle.apply_translation((0.065, 0.0, 0.015))
    values = {name: icp_conditioning(object_model(name, m.vertices, m.faces)) for name, m in [
        ("stem", cylinder(0.004, 0.2)), ("can", cylinder(0.05, 0.1)), ("block", box(0.1, 0.06, 0.04)),
        ("pot", trimesh.util.concatenate([cylinder(0.05, 0.1), handle]))]}
    assert values["stem"] < 0.01 and values["can"] < 0.01, values  # roll about the axis moves nothing
    assert values["pot"] > 0.08 and values["block"] > 0.15, values


def cabinet() -> trimesh.Trimesh:
    """A box the size of the suite's cabinets: 0.41 m^2 of surface, 11 times a cup's."""
    box = trimesh.creation.box(extents=[0.34, 0.27, 0.19])
    box.apply_translation([0, 0, 0.095])
    return box


def test_a_large_mesh_gets_samples_for_its_area_and_a_small_one_the_default_count() -> None:
    large, small = cabinet(), block()
    dense = object_model("c", large.vertices, large.faces, samples=1500, spacing=0.005)
    assert len(dense.points) >= 0.9 * large.area / 0.005 ** 2
    assert len(object_model("c", large.vertices, large.faces, samples=1500).points) <= 1500
    assert len(object_model("b", small.vertices, small.faces, samples=1500, spacing=0.005).points) <= 1500


def test_a_large_object_at_rest_fits_as_well_as_a_small_one_and_is_tracked_when_pushed() -> None:
    """Inliers are counted by the distance to the nearest sample: 1500 samples 16 mm apart on a cabinet counted
    most points on its surface as off it (fitness 0.4 at its true pose), and the tracker searched for it."""
    mesh = cabinet()
    cfg = TrackingConfig()
    T0 = pose(axis_angle([0, 0, 1], 0.3), [0.6, 0.0, 0.0])
    tracker = PoseTracker({"c": object_model("c", mesh.vertices, mesh.faces, samples=cfg.model_points,
                                              spacing=cfg.model_spacing)}, {"c": T0}, cfg, plane=PLANE)
    first = tracker.update(render("track", [(mesh, T0)], EYES))["c"]
    assert first.seen and first.fitness > 0.9, first
    for T1 in (pose(axis_angle([0, 0, 1], 0.3 + np.radians(3)), [0.62, 0.01, 0.0]),  # a nudge: ICP
               pose(axis_angle([0, 0, 1], 0.3), [0.6, 0.07, 0.0])):  # a 7 cm push: the recovery search
        r = tracker.update(render("track", [(mesh, T1)], EYES))["c"]
        dt, dr = errors(r.pose, T1)
        assert r.seen and dt < 5.0 and dr < 3.0, (dt, dr, r)
        tracker.set_pose("c", T0)


def test_the_surface_grid_marks_the_space_near_the_samples() -> None:
    from omnimanip_cli.perception.tracking import SurfaceGrid

    mesh = mug()
    model = object_model("mug", mesh.vertices, mesh.faces)
    cell, radius = 0.004, 0.008
    grid = SurfaceGrid.around(model.points, cell, radius)
    probe = np.random.default_rng(3).uniform(model.lo - 0.03, model.hi + 0.03, (20000, 3))
    d, _ = model.tree.query(probe)
    near = grid.contains(probe)
    slack = cell * np.sqrt(3)  # a point and a sample are each that far from their cells' centres at most
    assert near[d < radius - slack].all() and not near[d > radius + slack].any()
    assert grid.contains(probe.reshape(100, 200, 3)).shape == (100, 200)


def test_a_camera_filled_by_every_tracked_object_reads_fewer_pixels_and_one_with_a_small_object_all() -> None:
    frames = list(render("track", [], EYES).cameras.values())
    T0 = pose(axis_angle([0, 0, 1], 0.3), [0.6, 0.0, 0.0])
    large, small = object_model("c", cabinet().vertices, cabinet().faces), object_model("m", mug().vertices,
                                                                                          mug().faces)
    big_box, small_box = (T0, large.lo, large.hi), (T0, small.lo, small.hi)
    area = box_pixels(frames[0], *big_box)
    assert 2000 < area <= frames[0].width * frames[0].height
    strides = image_strides(frames, [big_box], 2000)
    assert strides[0] == int(np.sqrt(area / 2000)) >= 2
    # the smallest object in view decides: a mug beside the cabinet keeps every pixel
    assert image_strides(frames, [big_box, small_box], 2000) == [1, 1]
    # a box behind a camera may cover it all; one out of view covers nothing and leaves the stride at 1
    behind = (pose(np.eye(3), EYES[0] + (EYES[0] - np.array([0.5, 0.0, 0.03]))), large.lo, large.hi)
    assert box_pixels(frames[0], *behind) == frames[0].width * frames[0].height
    away = (pose(np.eye(3), [0.5, -1.5, 0.0]), small.lo, small.hi)  # in front, 45 degrees off its axis
    assert box_pixels(frames[0], *away) == 0.0 and image_strides(frames, [away], 2000)[0] == 1


def test_visibility_follows_what_hides_an_object_not_where_the_cameras_are() -> None:
    # the wrist camera moves with the hand: from farther away it reads fewer points of the same unhidden
    # object, which is no reason to doubt the fit (a pen holder was never re-targeted after a push); the
    # old count of inliers against the first fit's read 0.46 here
    mesh = mug()
    T0 = pose(np.eye(3), [0.5, 0.0, 0.0])
    centre = np.array([0.5, 0.0, 0.03])
    near = np.array([0.45, 0.1, 0.25])
    far = centre + 6.0 * (near - centre)  # 1.4 m away
    tracker = PoseTracker({"mug": object_model("mug", mesh.vertices, mesh.faces)}, {"mug": T0},
                          TrackingConfig(), plane=PLANE)
    first = tracker.update(render("track", [(mesh, T0)], [near]))["mug"]
    moved_back = tracker.update(render("track", [(mesh, T0)], [far]))["mug"]
    assert first.seen and moved_back.seen
    assert moved_back.visible is not None and 0.8 <= moved_back.visible <= 1.25, moved_back.visible
    # a wall between the camera and most of the mug: fewer points than it could give
    wall = trimesh.creation.box(extents=[0.4, 0.01, 0.14])
    hidden = tracker.update(render("track", [(mesh, T0), (wall, pose(np.eye(3), [0.5, 0.06, 0.07]))],
                                   [far]))["mug"]
    assert hidden.visible is not None and hidden.visible < 0.8 * moved_back.visible, hidden.visible

