import mujoco
import numpy as np
import pytest

from omnimanip_cli.sim.objects import (
    DISTRACTOR_KINDS, Body, SceneObject, add_open_box, add_open_cylinder, cup, dish, distractor,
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
