"""Evaluation devices: a displacement at a set time or stage, a slip that drops a held object."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.environment.config import DisplaceDevice, SlipDevice
from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.devices import DeviceEnvironment
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimConfigError


def built(task: str = "recycle_battery", seed: int = 1) -> SimEnvironment:
    env = SimEnvironment(task, image_size=(64, 64), cameras=())
    env.build(seed)
    return env


def test_devices_are_off_by_default() -> None:
    env = built()
    before = env.state.object_pose("bin")
    wrapped = DeviceEnvironment(env, DisplaceDevice(), SlipDevice())
    wrapped.on_stage(1)
    wrapped.step(1.0)
    assert np.allclose(env.state.object_pose("bin")[:3, 3], before[:3, 3], atol=1e-3) and wrapped.events == []


def test_displace_at_a_set_time_moves_the_passive_object_by_the_distance() -> None:
    env = built()
    before = env.state.object_pose("bin")
    wrapped = DeviceEnvironment(env, DisplaceDevice(enabled=True, at_time=0.3, direction_deg=90.0, distance=0.05),
                                SlipDevice())
    wrapped.step(0.2)
    assert np.allclose(env.state.object_pose("bin")[:3, 3], before[:3, 3], atol=1e-3)
    wrapped.step(0.5)
    moved = env.state.object_pose("bin")[:3, 3] - before[:3, 3]
    assert np.allclose(moved, [0.0, 0.05, 0.0], atol=3e-3), moved  # the last stage's passive object
    assert abs(wrapped.events[0][0] - 0.3) < 0.01 and "bin moved 5.0 cm" in wrapped.events[0][1]


def test_displace_after_a_stage_starts_fires_once() -> None:
    env = built()
    wrapped = DeviceEnvironment(env, DisplaceDevice(enabled=True, at_stage=0, after_seconds=0.1, object="battery"),
                                SlipDevice())
    before = env.state.object_pose("battery")
    wrapped.on_stage(0)
    wrapped.step(0.3)
    wrapped.on_stage(0)  # a re-plan starts the stage again: no second push
    wrapped.step(0.3)
    assert np.linalg.norm(env.state.object_pose("battery")[:2, 3] - before[:2, 3]) == pytest.approx(0.05, abs=3e-3)
    assert len(wrapped.events) == 1


def test_a_bad_stage_or_object_is_refused() -> None:
    with pytest.raises(SimConfigError, match="at_stage"):
        DeviceEnvironment(built(), DisplaceDevice(enabled=True, at_stage=5), SlipDevice())
    with pytest.raises(KeyError, match="no object"):
        DeviceEnvironment(built(), DisplaceDevice(enabled=True, object="teapot"), SlipDevice())


def test_slip_drops_the_held_object_and_friction_comes_back() -> None:
    env = built()
    wrapped = DeviceEnvironment(env, DisplaceDevice(), SlipDevice(enabled=True, at_stage=1, after_seconds=0.0,
                                                                  seconds=0.5))
    centre = env.state.part_position("battery", "center")
    yaw = float(np.arctan2(*env.state.object_pose("battery")[[1, 0], 0]))
    scripted.grasp_top_down(env, np.array([centre[0], centre[1], max(centre[2], 0.013)]), yaw=yaw)
    scripted.lift(env, 0.15)
    assert env.state.is_grasped("battery")
    friction = env.model.geom_friction.copy()
    wrapped.on_stage(1)
    wrapped.step(0.6)
    assert not env.state.is_grasped("battery") and env.state.gripper_opening() < 0.02
    np.testing.assert_array_equal(env.model.geom_friction, friction)
    assert "slip: friction of battery" in wrapped.events[0][1]
