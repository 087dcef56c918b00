"""Point candidates on small meshes built here: a mug with a handle, an open cylinder, a box, a lid with a
knob, a hammer, a pen, a laptop."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from omnimanip_cli.geometry.primitives import PointCandidate, _handle_grip_height, _opposite_pair, object_parts


def _union(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    return trimesh.util.concatenate(list(meshes))


def _box(ext, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=ext)
    m.apply_translation(centre)
    return m


def _open_cylinder(r: float = 0.04, h: float = 0.09, wall: float = 0.005) -> trimesh.Trimesh:
    outer = trimesh.creation.cylinder(radius=r, height=h, sections=48)
    outer.apply_translation((0, 0, h / 2))
    inner = trimesh.creation.cylinder(radius=r - wall, height=h, sections=48)
    inner.apply_translation((0, 0, h / 2 + 0.008))
    parts = [trimesh.creation.cylinder(radius=r, height=0.008, sections=48)]
    parts[0].apply_translation((0, 0, 0.004))
    for k in range(24):  # the wall as boxes round the rim, so the inside is open
        a = 2 * np.pi * k / 24
        b = _box((wall, 2 * np.pi * r / 24 + 0.002, h), ((r - wall / 2) * np.cos(a), (r - wall / 2) * np.sin(a), h / 2))
        b.apply_transform(trimesh.transformations.rotation_matrix(a, [0, 0, 1], [(r - wall / 2) * np.cos(a),
                                                                                  (r - wall / 2) * np.sin(a), h / 2]))
        parts.append(b)
    del outer, inner
    return _union(*parts)


def _names(parts) -> dict[str, np.ndarray]:
    return {c.name: c.p for c in parts.candidates}


def test_mug_handle_is_found_on_its_side_with_the_front_facing_it() -> None:
    mug = _union(_open_cylinder(), _box((0.01, 0.012, 0.06), (0.065, 0, 0.045)),
                 _box((0.03, 0.012, 0.01), (0.05, 0, 0.07)), _box((0.03, 0.012, 0.01), (0.05, 0, 0.02)))
    parts = object_parts(mug.vertices, mug.faces, open_top=True)
    names = _names(parts)
    assert "handle" in names and names["handle"][0] > 0.05, names
    assert parts.front is not None and parts.front[0] > 0.9
    assert "opening_center" in names and abs(names["opening_center"][2] - 0.09) < 0.005
    assert np.linalg.norm(names["opening_center"][:2]) < 0.01


def test_open_cylinder_has_an_opening_and_rim_but_no_handle() -> None:
    cup = _open_cylinder()
    parts = object_parts(cup.vertices, cup.faces, open_top=None)  # open top told by the geometry
    names = _names(parts)
    assert "opening_center" in names and sum(n.startswith("rim_") for n in names) == 4
    assert not any(n.startswith("handle") or n.startswith("spout") for n in names)


def test_box_has_ends_and_centres_only() -> None:
    box = trimesh.creation.box(extents=(0.08, 0.06, 0.05))
    box.apply_translation((0, 0, 0.025))
    parts = object_parts(box.vertices, box.faces, open_top=False)
    names = _names(parts)
    assert {"centroid", "bottom_center", "top_center", "end_+x", "end_-x"} <= set(names)
    assert not any(n.startswith(("handle", "spout", "tip", "top_part", "opening")) for n in names)
    np.testing.assert_allclose(names["end_+x"], [0.04, 0, 0.025], atol=0.003)


def test_lid_knob_is_the_narrower_top_part() -> None:
    lid = _union(_box((0.08, 0.08, 0.012), (0, 0, 0.006)), _box((0.015, 0.015, 0.02), (0, 0, 0.022)))
    parts = object_parts(lid.vertices, lid.faces, open_top=False)
    top = parts.get("top_part")
    assert top is not None and np.linalg.norm(top.p[:2]) < 0.005 and 0.012 < top.p[2] < 0.032


def test_hammer_ends_are_told_apart_by_thickness_not_by_axis_sign() -> None:
    for sign in (1.0, -1.0):
        hammer = _union(_box((0.17, 0.022, 0.016), (-sign * 0.03, 0, 0.008)),
                        _box((0.06, 0.09, 0.03), (sign * 0.085, 0, 0.015)))
        parts = object_parts(hammer.vertices, hammer.faces, open_top=False)
        names = _names(parts)
        assert np.sign(names["tip_thick"][0]) == sign and np.sign(names["tip_thin"][0]) == -sign
        assert abs(names["head_bottom"][2]) < 0.002 and np.sign(names["head_bottom"][0]) == sign
        assert np.sign(names["handle"][0]) == -sign or abs(names["handle"][0]) < 0.02
        assert parts.long_axis is not None and np.sign(parts.long_axis[0]) == sign


def test_pen_ends_alike_are_flagged() -> None:
    pen = trimesh.creation.cylinder(radius=0.006, height=0.14, sections=24)
    pen.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    pen.apply_translation((0, 0, 0.006))
    parts = object_parts(pen.vertices, pen.faces, open_top=False)
    tips = [c for c in parts.candidates if c.kind == "tip"]
    assert len(tips) == 2 and all(c.flagged and "alike" in c.flagged for c in tips)


def test_laptop_lid_gives_a_hinge_on_the_base_and_its_opening_angle() -> None:
    base = _box((0.22, 0.3, 0.018), (0, 0, 0.009))
    lid = _box((0.008, 0.3, 0.2), (0.105, 0, 0.118))  # standing upright on the base's +x edge
    laptop = _union(base, lid)
    parts = object_parts(laptop.vertices, laptop.faces, open_top=False)
    assert parts.hinge is not None
    assert abs(abs(parts.hinge.axis[1]) - 1.0) < 0.05 and abs(parts.hinge.origin[0] - 0.1) < 0.02
    assert 80 < parts.hinge.opening_deg < 100
    assert parts.get("panel_push") is not None


def test_a_stem_lying_lower_than_the_skirt_keeps_its_far_end_and_a_skirt_of_noise_goes() -> None:
    # a flower: a 4 cm head and a 18 cm stem 8 mm thick lying on the table, lower than the 12 mm band the skirt
    # test looks at; the stem's thin end is its far end, 20 cm from the head's far side
    head = trimesh.creation.icosphere(subdivisions=3, radius=0.02)
    head.apply_translation((0.09, 0, 0.02))
    stem = _box((0.18, 0.008, 0.008), (-0.02, 0, 0.004))
    parts = object_parts(_union(head, stem).vertices, _union(head, stem).faces, open_top=False)
    names = _names(parts)
    assert abs(names["tip_thin"][0] - (-0.11)) < 0.01, names["tip_thin"]
    # a cup (4 cm radius) with a 2.5 cm rim of table points round its foot: the rim is a skirt, not a part
    cup = _open_cylinder()
    rim = trimesh.creation.annulus(r_min=0.038, r_max=0.065, height=0.004, sections=48)
    rim.apply_translation((0, 0, 0.002))
    parts = object_parts(_union(cup, rim).vertices, _union(cup, rim).faces, open_top=True)
    assert float(np.ptp(parts.samples[:, 0])) < 0.11  # the footprint and its 1.2 cm margin


def _flower_missing_its_stem_end() -> tuple[trimesh.Trimesh, trimesh.Trimesh]:
    """(mesh, head): a reconstruction that kept 12 cm of an 18 cm stem (its end at x = -0.05, the true end at -0.11)."""
    head = trimesh.creation.icosphere(subdivisions=3, radius=0.02)
    head.apply_translation((0.09, 0, 0.02))
    return _union(head, _box((0.12, 0.008, 0.008), (0.01, 0, 0.004))), head


def test_a_stem_end_the_mesh_lost_is_taken_from_the_observed_points() -> None:
    # the cameras saw all of the stem
    mesh, head = _flower_missing_its_stem_end()
    rng = np.random.default_rng(0)
    seen_stem = np.column_stack([rng.uniform(-0.11, 0.07, 300), rng.uniform(-0.004, 0.004, 300), np.full(300, 0.008)])
    seen_head = head.sample(200, seed=1)
    parts = object_parts(mesh.vertices, mesh.faces, open_top=False, observed=np.concatenate([seen_stem, seen_head]))
    assert abs(_names(parts)["tip_thin"][0] - (-0.11)) < 0.01
    parts = object_parts(mesh.vertices, mesh.faces, open_top=False)
    assert abs(_names(parts)["tip_thin"][0] - (-0.05)) < 0.01


def test_a_sparsely_seen_stem_end_is_kept_and_a_stray_reading_is_not() -> None:
    # the stem's last 2.4 cm lie within the depth noise of the table: a reading every 4 mm there; the bulk of the
    # 300 stem readings and the head's 200 stop 2.4 cm short (the 99th percentile of them all stopped 2 cm short)
    mesh, head = _flower_missing_its_stem_end()
    rng = np.random.default_rng(0)
    bulk = np.column_stack([rng.uniform(-0.086, 0.07, 300), rng.uniform(-0.004, 0.004, 300), np.full(300, 0.008)])
    ends = np.linspace(-0.11, -0.09, 6)
    sparse = np.column_stack([ends, np.zeros(6), np.full(6, 0.004)])
    seen = np.concatenate([bulk, sparse, head.sample(200, seed=1)])
    parts = object_parts(mesh.vertices, mesh.faces, open_top=False, observed=seen)
    assert abs(_names(parts)["tip_thin"][0] - (-0.11)) < 0.005, _names(parts)["tip_thin"]
    stray = np.array([[-0.15, 0.0, 0.004]])  # one reading 4 cm past the end
    parts = object_parts(mesh.vertices, mesh.faces, open_top=False, observed=np.concatenate([seen, stray]))
    assert abs(_names(parts)["tip_thin"][0] - (-0.11)) < 0.005, _names(parts)["tip_thin"]


@pytest.mark.parametrize("smear", ["strip_round_the_foot", "short_smear_behind"])
def test_a_low_smear_beyond_a_handle_is_skirt_not_a_lying_part(smear: str) -> None:
    # a mug's handle 1.5 to 8 cm above the table; beyond it a reconstruction grew low table points: a strip running
    # round the foot (10 cm along, 5 cm out) or a short smear reaching 3 cm out. Kept as a part lying flat, either
    # joins the handle and pulls its point down to the table (pour_tea 10083)
    mug = _union(_open_cylinder(), _box((0.01, 0.012, 0.06), (0.065, 0, 0.045)),
                 _box((0.03, 0.012, 0.01), (0.05, 0, 0.07)), _box((0.03, 0.012, 0.01), (0.05, 0, 0.02)))
    if smear == "strip_round_the_foot":
        low = _box((0.03, 0.10, 0.004), (0.097, 0, 0.002))
    else:
        low = _box((0.03, 0.012, 0.004), (0.097, 0, 0.002))
    mesh = _union(mug, low)
    names = _names(object_parts(mesh.vertices, mesh.faces, open_top=True))
    assert "handle" in names and names["handle"][2] > 0.025, names


@pytest.mark.parametrize("third_part", [False, True])
def test_a_teapots_spout_and_handle_are_told_apart_with_a_third_part_beside_them(third_part: bool) -> None:
    # a body with a handle loop on -x and a spout that does not rise on +x (its mouth higher than the handle's
    # outer bar); a bulge of the reconstruction on +y must not turn the spout into a handle (pour_tea 10087)
    body = trimesh.creation.cylinder(radius=0.05, height=0.1, sections=48)
    body.apply_translation((0, 0, 0.05))
    handle = [_box((0.01, 0.012, 0.06), (-0.085, 0, 0.05)), _box((0.04, 0.012, 0.01), (-0.065, 0, 0.08)),
              _box((0.04, 0.012, 0.01), (-0.065, 0, 0.025))]
    spout = _box((0.05, 0.02, 0.02), (0.07, 0, 0.08))
    bulge = [_box((0.03, 0.03, 0.04), (0.0, 0.06, 0.05))] if third_part else []
    mesh = _union(body, *handle, spout, *bulge)
    names = _names(object_parts(mesh.vertices, mesh.faces, open_top=False))
    assert names["handle"][0] < -0.07, names
    assert names["spout_tip"][0] > 0.08, names



def test_a_wide_spouts_point_is_its_mouths_centre_not_its_lip() -> None:
    # a square tube 3.6 cm inside rising 35 degrees out of a pot (the simulated teapot's spout): its end has a low
    # lip furthest out and a high one further in. The stream leaves through the mouth's centre; aiming the low
    # lip put the mouth 2-3 cm off over the cup (pour_tea dev seeds 620-635)
    body = trimesh.creation.cylinder(radius=0.05, height=0.1, sections=48)
    body.apply_translation((0, 0, 0.05))
    handle = [_box((0.01, 0.012, 0.06), (-0.085, 0, 0.05)), _box((0.04, 0.012, 0.01), (-0.065, 0, 0.08)),
              _box((0.04, 0.012, 0.01), (-0.065, 0, 0.025))]
    bore, plate, length, rise = 0.036, 0.006, 0.06, np.radians(35.0)
    axis = np.array([np.cos(rise), 0.0, np.sin(rise)])
    base = np.array([0.03, 0.0, 0.062])
    R = np.array([[np.cos(rise), 0.0, -np.sin(rise)], [0.0, 1.0, 0.0], [np.sin(rise), 0.0, np.cos(rise)]])
    off = bore / 2 + plate / 2
    plates = []
    wide = (length, bore + 2 * plate, plate)  # roof and floor
    for ext, centre in ((wide, (0, 0, off)), (wide, (0, 0, -off)),
                        ((length, plate, bore), (0, off, 0)), ((length, plate, bore), (0, -off, 0))):
        m = trimesh.creation.box(extents=ext)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = R @ np.asarray(centre) + base + axis * length / 2
        m.apply_transform(T)
        plates.append(m)
    mouth = base + axis * length
    mesh = _union(body, *handle, *plates)
    names = _names(object_parts(mesh.vertices, mesh.faces, open_top=False))
    assert np.linalg.norm(names["spout_tip"] - mouth) < 0.008, (names["spout_tip"], mouth)


def test_a_handle_whose_outer_bar_lost_its_lower_half_is_grasped_no_higher_than_its_middle() -> None:
    # samples of a handle 1.5 to 8.5 cm high, 3 cm out: both spokes, the outer bar kept only from 5.5 cm up
    rng = np.random.default_rng(0)
    upper = np.column_stack([rng.uniform(0.0, 0.03, 200), np.zeros(200), rng.uniform(0.08, 0.085, 200)])
    lower = np.column_stack([rng.uniform(0.0, 0.015, 200), np.zeros(200), rng.uniform(0.015, 0.02, 200)])
    bar = np.column_stack([rng.uniform(0.026, 0.03, 100), np.zeros(100), rng.uniform(0.055, 0.085, 100)])
    part = np.concatenate([upper, lower, bar])
    assert _handle_grip_height(part, part[:, 0]) < 0.06
    whole_bar = np.column_stack([rng.uniform(0.026, 0.03, 200), np.zeros(200), rng.uniform(0.015, 0.085, 200)])
    part = np.concatenate([upper, lower, whole_bar])
    assert abs(_handle_grip_height(part, part[:, 0]) - 0.05) < 0.01  # about halfway: the bar's rule
    # a strip of noise on the table reaching out below a handle whose lower half is missing is no part of it
    strip = np.column_stack([rng.uniform(0.0, 0.04, 60), np.zeros(60), rng.uniform(0.002, 0.01, 60)])
    part = np.concatenate([upper, bar, strip])
    assert _handle_grip_height(part, part[:, 0]) > 0.05
    # only the upper spoke kept: the grasp goes no higher than 0.45 of the vessel's height (a 12 cm pot: 5.4 cm)
    part = upper
    assert _handle_grip_height(part, part[:, 0]) > 0.08
    assert abs(_handle_grip_height(part, part[:, 0], floor=0.0, top=0.12) - 0.054) < 1e-9


def test_the_opposite_pair_is_read_with_at_most_one_smaller_part_beside_it() -> None:
    def part(azimuth_deg: float) -> PointCandidate:
        a = np.radians(azimuth_deg)
        return PointCandidate("handle", "handle", np.zeros(3), "", normal=np.array([np.cos(a), np.sin(a), 0.0]))

    assert _opposite_pair([part(0), part(180)], [0.04, 0.04]) == (0, 1)
    assert _opposite_pair([part(0), part(90), part(180)], [0.05, 0.02, 0.04]) == (0, 2)
    assert _opposite_pair([part(0), part(90), part(180)], [0.05, 0.06, 0.04]) is None  # the third reaches further
    assert _opposite_pair([part(0), part(60)], [0.04, 0.04]) is None  # not opposite
    # a cabinet with its drawer out: many parts, no teapot
    assert _opposite_pair([part(0), part(90), part(180), part(270)], [0.3, 0.03, 0.07, 0.02]) is None


def test_a_rim_sampled_unevenly_has_its_circles_centre_not_its_mean() -> None:
    from omnimanip_cli.geometry.primitives import rim_centre

    rng = np.random.default_rng(0)
    near = rng.uniform(-0.6 * np.pi, 0.6 * np.pi, 300)  # the arc facing the camera, densely sampled
    far = rng.uniform(0.6 * np.pi, 1.4 * np.pi, 40)
    ang = np.r_[near, far]
    r = 0.04 + rng.normal(0.0, 0.001, len(ang))
    xy = np.c_[0.1 + r * np.cos(ang), -0.2 + r * np.sin(ang)]
    assert np.linalg.norm(xy.mean(axis=0) - [0.1, -0.2]) > 0.01  # the mean leans to the dense arc
    assert np.linalg.norm(rim_centre(xy) - [0.1, -0.2]) < 0.002


def test_a_straight_rim_edge_keeps_its_mean() -> None:
    from omnimanip_cli.geometry.primitives import rim_centre

    xy = np.c_[np.linspace(-0.05, 0.05, 40), np.full(40, 0.02)]
    bent = xy + np.c_[np.zeros(40), np.random.default_rng(0).normal(0.0, 0.0005, 40)]  # a straight edge, noisy
    assert np.allclose(rim_centre(bent), bent.mean(axis=0))
    assert np.allclose(rim_centre(xy), xy.mean(axis=0))
    assert np.allclose(rim_centre(xy[:5]), xy[:5].mean(axis=0))


def _cabinet_seen_from_above(open_by: float) -> tuple[trimesh.Trimesh, np.ndarray]:
    """A cabinet 28 cm deep (x from -0.14 to 0.14), its top drawer out by ``open_by`` with a bar handle, as a mesh
    filled down to the table, and the points a camera straight above saw: the carcass top at 20 cm, the drawer's
    floor at 12 cm, its 1.5 cm front plate's top at 20 cm."""
    front = 0.14 + open_by
    mesh = _union(_box((0.28 + open_by, 0.28, 0.2), (open_by / 2, 0, 0.1)),
                  _box((0.035, 0.012, 0.012), (front + 0.0175, 0.05, 0.175)),
                  _box((0.035, 0.012, 0.012), (front + 0.0175, -0.05, 0.175)),
                  _box((0.012, 0.112, 0.012), (front + 0.029, 0, 0.175)))
    xs, ys = np.meshgrid(np.arange(-0.14, front, 0.004), np.arange(-0.13, 0.13, 0.004))
    x, y = xs.ravel(), ys.ravel()
    z = np.where((x > 0.14) & (x < front - 0.015) & (np.abs(y) < 0.12), 0.12, 0.2)
    bar = np.column_stack([np.full(28, front + 0.029), np.linspace(-0.055, 0.055, 28), np.full(28, 0.181)])
    return mesh, np.concatenate([np.column_stack([x, y, z]), bar])


def test_an_open_drawer_seen_from_above_reaches_as_far_back_as_its_floor_is_seen() -> None:
    mesh, seen = _cabinet_seen_from_above(0.12)
    parts = object_parts(np.asarray(mesh.vertices), np.asarray(mesh.faces), open_top=False, observed=seen)
    assert parts.front is not None and parts.front[0] > 0.9  # the side carrying the handle
    assert parts.open_depth is not None and abs(parts.open_depth - 0.12) <= 0.015
    # the box is long (42 cm): its corners, rounded off by the opening, stay the box's and do not pull the handle
    # aside, and the loop the handle makes with the front is no bump of the body
    handle = parts.get("handle")
    assert handle is not None and abs(handle.p[1]) < 0.01
    assert parts.handle_reach is not None and parts.handle_reach >= 0.03
    mesh, seen = _cabinet_seen_from_above(0.0)  # closed: its top is the carcass top all the way
    parts = object_parts(np.asarray(mesh.vertices), np.asarray(mesh.faces), open_top=False, observed=seen)
    assert parts.front is not None and parts.open_depth is None


def _open_box(ext, centre, wall: float = 0.012) -> list[trimesh.Trimesh]:
    """A box without its top: floor and four walls (a drawer)."""
    (dx, dy, dz), (cx, cy, cz) = ext, centre
    return [_box((dx, dy, wall), (cx, cy, cz - dz / 2 + wall / 2)),
            *[_box((wall, dy, dz), (cx + k * (dx / 2 - wall / 2), cy, cz)) for k in (-1, 1)],
            *[_box((dx, wall, dz), (cx, cy + k * (dy / 2 - wall / 2), cz)) for k in (-1, 1)]]


def test_a_drawer_seen_whole_is_part_of_a_large_box_and_its_bar_is_grasped_in_its_middle() -> None:
    # a large cabinet (42 x 32 cm carcass) with its drawer 16 cm out, meshed as seen from the robot's side: the
    # drawer an open box, not filled. Its bar was seen densely at one end (nearer the camera), sparsely at the other
    out = 0.16
    front = 0.21 + out
    carcass = _box((0.42, 0.32, 0.22), (0.0, 0.0, 0.11))
    drawer = _open_box((out + 0.02, 0.27, 0.08), (0.21 + out / 2 - 0.01, 0.0, 0.17))
    bar = [_box((0.035, 0.012, 0.012), (front + 0.0175, 0.06, 0.19)),
           _box((0.035, 0.012, 0.012), (front + 0.0175, -0.06, 0.19)),
           _box((0.012, 0.132, 0.012), (front + 0.029, 0.0, 0.19))]
    mesh = _union(carcass, *drawer, *bar)
    rng = np.random.default_rng(1)
    ys = np.concatenate([rng.uniform(0.02, 0.065, 40), rng.uniform(-0.065, 0.02, 20)])  # 4:1 as in the sim
    seen_bar = np.column_stack([np.full(len(ys), front + 0.034), ys, np.full(len(ys), 0.19)])
    xs, yy = np.meshgrid(np.arange(-0.21, front, 0.005), np.arange(-0.16, 0.16, 0.005))
    x, y = xs.ravel(), yy.ravel()
    inside = (x > 0.21) & (x < front - 0.012) & (np.abs(y) < 0.123)
    seen = np.concatenate([np.column_stack([x, y, np.where(inside, 0.142, 0.21)]), seen_bar])
    parts = object_parts(np.asarray(mesh.vertices), np.asarray(mesh.faces), open_top=False, observed=seen)
    assert parts.boxy and parts.front is not None and parts.front[0] > 0.99
    handle = parts.get("handle")
    assert handle is not None and abs(handle.p[1]) < 0.012 and abs(handle.p[0] - (front + 0.03)) < 0.015
    assert parts.open_depth is not None and abs(parts.open_depth - out) <= 0.02


def test_an_open_drawers_depth_counts_from_its_front_plate_when_the_body_lost_the_plate() -> None:
    from omnimanip_cli.geometry.primitives import _open_depth, _plate_front

    out = 0.12
    front = 0.14 + out
    g = np.arange(-0.12, 0.12, 0.004)
    top = [(x, y, 0.2) for x in np.arange(-0.14, 0.14, 0.004) for y in g]  # the carcass top
    floor = [(x, y, 0.12) for x in np.arange(0.14, front - 0.05, 0.004) for y in g]  # behind the plate: hidden
    plate = [(front - d, y, z) for d in (0.0, 0.003) for y in g for z in np.arange(0.12, 0.2, 0.005)]
    bar = [(front + 0.03, y, 0.18) for y in np.linspace(-0.055, 0.055, 40)]
    seen = np.array(top + floor + plate + bar)
    x = np.array([1.0, 0.0, 0.0])
    inside = 0.19  # the body's face as the opening left it: inside the drawer, the plate cut off
    assert abs(_plate_front(seen, x, inside) - front) <= 0.01
    depth = _open_depth(seen, x, inside)
    assert depth is not None and abs(depth - out) <= 0.015
    assert _plate_front(seen, x, front) == front  # a face at the plate stays where it is
    closed = np.array([(x_, y, 0.2) for x_ in np.arange(-0.14, 0.14, 0.004) for y in g] + bar)
    assert _open_depth(closed, x, 0.14) is None
