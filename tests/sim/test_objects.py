import mujoco
import numpy as np
import pytest

from omnimanip_cli.sim.objects import (
    DISTRACTOR_KINDS,
    STIFF_CONTACT,
    Body,
    SceneObject,
    add_bar_handle,
    add_loop_handle,
    add_open_box,
    add_open_cylinder,
    cup,
    dish,
    distractor,
    point_in_open_cylinder,
)


def _compile(*bodies: Body) -> mujoco.MjModel:
    xml = "<mujoco><worldbody>" + "".join(b.to_xml() for b in bodies) + "</worldbody></mujoco>"
    return mujoco.MjModel.from_xml_string(xml)


def test_names_follow_object_slash_part() -> None:
    body = Body("cabinet", pos=(0.5, 0, 0))
    body.box("frame", (0.1, 0.1, 0.1), (0, 0, 0.1))
    drawer = body.child("drawer", pos=(0.1, 0, 0.1))
    drawer.joint("slide", "slide", (1, 0, 0), range=(0.0, 0.15))
    drawer.box("front", (0.01, 0.08, 0.05))
    drawer.site("handle", (0.03, 0, 0))
    model = _compile(body)
    assert model.body("cabinet/drawer").id > 0
    assert model.joint("cabinet/drawer/slide").id >= 0
    assert model.site("cabinet/drawer/handle").id >= 0
    assert model.geom("cabinet/drawer/front").id >= 0
    np.testing.assert_allclose(model.jnt_range[model.joint("cabinet/drawer/slide").id], [0.0, 0.15])


def test_open_containers_are_hollow_and_closed() -> None:
    body = Body("holder", free=True)
    add_open_cylinder(body, "", 0.03, 0.1, 0.005, 0.006, (1, 1, 1, 1), n_walls=12)
    box = Body("bin", pos=(0.5, 0, 0))
    add_open_box(box, "", (0.1, 0.08), 0.06, 0.008, 0.008, (0, 1, 0, 1))
    model = _compile(body, box)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    # a ray down the axis reaches the floor of the holder, not a wall
    geom = np.array([-1], dtype=np.int32)
    dist = mujoco.mj_ray(model, data, np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)
    assert model.geom(geom[0]).name == "holder/base" and abs(dist - (0.5 - 0.006)) < 1e-6
    # horizontal rays from the axis hit a wall in every direction (no gaps between wall boxes)
    for theta in np.linspace(0, 2 * np.pi, 37):
        d = np.array([np.cos(theta), np.sin(theta), 0.0])
        dist = mujoco.mj_ray(model, data, np.array([0.0, 0.0, 0.05]), d, None, 1, -1, geom)
        assert 0.02 < dist < 0.031 and model.geom(geom[0]).name.startswith("holder/wall")
    assert model.site("holder/rim").id >= 0 and model.site("bin/opening").id >= 0


def test_whole_objects_compile_with_their_parts() -> None:
    cup_body, dims = cup("cup", 1.1)
    dish_body, _ = dish("dish")
    model = _compile(cup_body, dish_body)
    for site in ("cup/rim", "cup/bottom", "cup/handle", "dish/top"):
        assert model.site(site).id >= 0
    assert dims["outer_radius"] == pytest.approx(0.033)
    for kind in DISTRACTOR_KINDS:
        body, extents, radius = distractor(kind, kind, 1.0, (1, 0, 0, 1))
        _compile(body)
        assert len(extents) == 3 and radius > 0
    with pytest.raises(ValueError, match="known"):
        distractor("spaceship", "x", 1.0, (1, 0, 0, 1))


def test_scene_object_requires_matching_root_name() -> None:
    with pytest.raises(ValueError, match="root body"):
        SceneObject("cup", "task", "cup", Body("mug"), (0.1, 0.1, 0.1))


def _world(*bodies: Body) -> str:
    excludes = "".join(f'<exclude body1="{a}" body2="{b}"/>' for body in bodies for a, b in body.contact_excludes())
    return ("<mujoco><worldbody>" + "".join(b.to_xml() for b in bodies) + "</worldbody>"
            f"<contact>{excludes}</contact></mujoco>")


def test_fixed_bases_exclude_their_moving_children() -> None:
    base = Body("console", pos=(0, 0, 0.1))
    base.box("housing", (0.05, 0.05, 0.05))
    cap = base.child("cap", pos=(0, 0, 0.04))  # overlaps the housing
    cap.joint("press", "slide", (0, 0, -1), (0.0, 0.01))
    cap.box("disc", (0.02, 0.02, 0.02))
    knob = cap.child("knob", pos=(0, 0, 0.03))  # its parent moves: MuJoCo filters this pair itself
    knob.joint("turn", "hinge", (0, 0, 1))
    knob.box("bar", (0.015, 0.005, 0.004))  # inside the cap's disc, above the plate
    shelf = base.child("shelf")  # no joint: welded to the world like the base
    shelf.box("plate", (0.08, 0.05, 0.005), (0.07, 0, 0.06))  # through the cap
    slider = shelf.child("slider", pos=(0.12, 0, 0.07))  # on the plate
    slider.joint("slide", "slide", (1, 0, 0))
    slider.box("block", (0.01, 0.01, 0.01))
    assert base.contact_excludes() == [("console", "console/cap"), ("console/shelf", "console/cap"),
                                       ("console", "console/shelf/slider"), ("console/shelf", "console/shelf/slider")]
    loose = Body("cup", free=True)
    loose.child("lid").joint("hinge", "hinge", (0, 1, 0))
    assert loose.contact_excludes() == []

    model = mujoco.MjModel.from_xml_string(_world(base))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0  # the cap sits in the housing and the plate, the slider on the plate: excluded
    bare = mujoco.MjModel.from_xml_string("<mujoco><worldbody>" + base.to_xml() + "</worldbody></mujoco>")
    bare_data = mujoco.MjData(bare)
    mujoco.mj_forward(bare, bare_data)
    assert bare_data.ncon > 0  # without them they collide (what the excludes are for)


def test_every_fixed_task_object_has_its_excludes_in_the_world() -> None:
    from omnimanip_cli.sim.cameras import CameraSpec
    from omnimanip_cli.sim.tasks import get_task, task_ids
    from omnimanip_cli.sim.world import scene_xml

    for task_id in task_ids():
        scene = get_task(task_id).build(np.random.default_rng(0))
        xml = scene_xml(scene, CameraSpec(0.0, 45.0), (64, 64))
        model = mujoco.MjModel.from_xml_string(xml)
        pairs = {tuple(sorted((model.body(s >> 16).name, model.body(s & 0xFFFF).name)))
                 for s in model.exclude_signature}
        for obj in scene.objects:
            for a, b in obj.body.contact_excludes():
                assert tuple(sorted((a, b))) in pairs, (task_id, a, b)
        assert "<exclude" not in scene.extra_xml.get("contact", ""), task_id  # the world adds them, not tasks


def test_gravcomp_object_joint_and_extra_joint_attributes() -> None:
    body = Body("laptop")
    body.box("base", (0.1, 0.1, 0.01))
    lid = body.child("lid", pos=(0.1, 0, 0.02), gravcomp=1.0)
    name = lid.joint("hinge", "hinge", (0, 1, 0), (0.0, 2.0), object_joint=True, solreffriction="0.004 1")
    lid.box("shell", (0.1, 0.1, 0.004), (-0.1, 0, 0))
    latch = lid.child("latch")
    assert name == "laptop/hinge" and latch.object_name == "laptop"
    assert latch.joint("slide", "slide", (1, 0, 0)) == "laptop/lid/latch/slide"
    latch.box("tab", (0.005, 0.005, 0.005))
    model = _compile(body)
    assert model.joint("laptop/hinge").id >= 0
    assert model.body_gravcomp[model.body("laptop/lid").id] == 1.0
    assert model.body_gravcomp[model.body("laptop").id] == 0.0
    np.testing.assert_allclose(model.dof_solref[model.joint("laptop/hinge").dofadr[0]], [0.004, 1.0])


def test_handles_take_contact_settings() -> None:
    body = Body("drawer")
    add_bar_handle(body, "handle", (0.1, 0, 0.05), 0.1, 0.008, 0.05, "y", (1, 1, 1, 1), contact=STIFF_CONTACT)
    add_loop_handle(body, "loop_", 0.03, 0.02, 0.06, 0.02, 0.008, (1, 1, 1, 1))
    model = _compile(body)
    for geom in ("drawer/handle", "drawer/handle_post_a", "drawer/handle_post_b"):
        np.testing.assert_allclose(model.geom(geom).solref, [0.004, 1.0])
        np.testing.assert_allclose(model.geom(geom).solimp[:3], [0.95, 0.99, 0.001])
    np.testing.assert_allclose(model.geom("drawer/loop_handle_bar").solref, [0.02, 1.0])  # MuJoCo's default


def test_point_in_open_cylinder() -> None:
    T = np.eye(4)
    T[:3, 3] = (0.5, 0.1, 0.0)
    def inside(p: tuple[float, float, float], **kw: float) -> bool:
        return bool(point_in_open_cylinder(T, np.array(p), 0.02, 0.006, 0.08, **kw)["inside"])
    assert inside((0.5, 0.1, 0.01)) and inside((0.515, 0.1, 0.05))
    assert not inside((0.525, 0.1, 0.05))  # outside the inner radius
    assert not inside((0.5, 0.1, 0.09))  # above the rim
    assert inside((0.5, 0.1, 0.005)) and not inside((0.5, 0.1, 0.005), slack=0.0)  # penetration slack
    assert not inside((0.5, 0.1, 0.003))
    where = point_in_open_cylinder(T, np.array([0.51, 0.1, 0.03]), 0.02, 0.006, 0.08)
    assert where["radial"] == pytest.approx(0.01) and where["height"] == pytest.approx(0.03) and where["below_rim"]
