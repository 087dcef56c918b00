"""Evaluation devices: disturbances the simulator applies during an execution, off by default.

They are measurement instruments, not part of any task: with them a benchmark asks whether closed-loop
execution recovers from what open-loop execution cannot (the paper's disturbed trials). The pipeline
sees their effect only through observations and what the robot senses.

- ``displace``: at a set time, or a set time after a stage starts, teleport an object horizontally by
  ``distance`` metres (the passive object of that stage by default: the target moves under the robot).
  A held object is never displaced (the device notes that it did nothing).
- ``slip``: at a set time or stage, the friction between the fingers and whatever they hold drops by
  ``friction_scale`` for ``seconds``, so the object slides in the hand or falls out of it.

``DeviceEnvironment`` wraps a SimEnvironment: the protocol goes through unchanged but for the sensor
noise on observations, ``step`` splits at a device's firing time, ``on_stage`` is the executor's stage
listener, ``success`` is the task's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.environment.config import DisplaceDevice, SlipDevice
from omnimanip_cli.environment.protocol import Environment, Observation
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.depth_noise import noise_model, noisy_observation
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimConfigError


@dataclass
class _Pending:
    kind: str  # displace | slip_start | slip_end
    at: float
    stage: int | None = None


class DeviceEnvironment(Environment):
    def __init__(self, env: SimEnvironment, displace: DisplaceDevice, slip: SlipDevice,
                 depth_noise: str = "none") -> None:
        self.inner = env
        self.displace, self.slip = displace, slip
        noise_model(depth_noise)  # refuses an unknown level
        self.depth_noise = depth_noise
        self._observations = 0
        self.events: list[tuple[float, str]] = []
        self._pending: list[_Pending] = []
        self._saved_friction: dict[int, np.ndarray] = {}
        stages = len(env.task.expected_stages)
        self._stage_triggers: dict[int, list[str]] = {}
        for kind, device in (("displace", displace), ("slip_start", slip)):
            if not device.enabled:
                continue
            if device.at_time is not None:
                self._pending.append(_Pending(kind, float(device.at_time)))
            elif device.at_stage is not None:
                stage = device.at_stage if device.at_stage >= 0 else stages + device.at_stage
                if not 0 <= stage < stages:
                    raise SimConfigError(f"execute.sim.{kind.split('_')[0]}.at_stage: {device.at_stage} is not a "
                                         f"stage of {env.task.id} ({stages} stages)")
                self._stage_triggers.setdefault(stage, []).append(kind)
        if displace.enabled and displace.object is not None:
            env.scene.object(displace.object)  # KeyError names the known objects

    # -- protocol ------------------------------------------------------------------------
    def reset(self, seed: int) -> Observation:
        return self.inner.reset(seed)

    def observe(self) -> Observation:
        """The cameras through the sensor noise, drawn afresh for every observation (index 0 was the capture's)."""
        self._observations += 1
        obs = self.inner.observe()
        if self.depth_noise == "none":
            return obs
        return noisy_observation(obs, self.depth_noise, int(self.inner.seed or 0), self._observations)

    def command(self, ee_pose_target: np.ndarray, gripper: float) -> None:
        self.inner.command(ee_pose_target, gripper)

    def step(self, seconds: float) -> None:
        end = self.inner.time + seconds
        while True:
            due = [p for p in self._pending if p.at <= end + 1e-9]
            if not due:
                break
            first = min(due, key=lambda p: p.at)
            if first.at > self.inner.time + 1e-9:
                self.inner.step(first.at - self.inner.time)
            self._pending.remove(first)
            self._fire(first)
        if end > self.inner.time + 1e-9:
            self.inner.step(end - self.inner.time)

    @property
    def time(self) -> float:
        return self.inner.time

    def ee_pose(self) -> np.ndarray:
        return self.inner.ee_pose()

    def gripper_state(self) -> float:
        return self.inner.gripper_state()

    def close(self) -> None:
        self.inner.close()

    # -- evaluation ----------------------------------------------------------------------
    def success(self) -> bool:
        return self.inner.success()

    def on_stage(self, stage: int) -> None:
        """The executor starts ``stage`` (again after a re-plan: a device fires once)."""
        for kind in self._stage_triggers.pop(stage, []):
            device = self.displace if kind == "displace" else self.slip
            self._pending.append(_Pending(kind, self.inner.time + device.after_seconds, stage))

    def _note(self, text: str) -> None:
        self.events.append((self.inner.time, text))

    def _fire(self, p: _Pending) -> None:
        if p.kind == "displace":
            self._displace(p.stage)
        elif p.kind == "slip_start":
            self._slip_start()
        else:
            self._slip_end()

    def _displace(self, stage: int | None) -> None:
        env, cfg = self.inner, self.displace
        name = cfg.object
        if name is None:
            stages = env.task.expected_stages
            name = stages[stage if stage is not None else -1][2]
        if name is None:
            self._note("displace: the stage has no passive object; nothing moved")
            return
        state = env.state
        if state.is_grasped(name):
            self._note(f"displace: {name} is held; nothing moved")
            return
        if cfg.direction_deg is not None:
            azimuth = np.radians(cfg.direction_deg)
        else:
            azimuth = float(np.random.default_rng([int(env.seed or 0), 30]).uniform(-np.pi, np.pi))
        T = state.object_pose(name)
        T[:3, 3] += cfg.distance * np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
        try:
            state.set_object_pose(name, T)
        except KeyError:
            raise SimConfigError(f"execute.sim.displace.object: {name!r} has no free joint (fixed or "
                                 "articulated objects cannot be displaced)") from None
        state.forward()
        self._note(f"displace: {name} moved {cfg.distance * 100:.1f} cm towards azimuth "
                   f"{np.degrees(azimuth):.0f} deg")

    def _slip_start(self) -> None:
        env = self.inner
        state = env.state
        held = [o.name for o in env.scene.objects if state.is_grasped(o.name)]
        if not held:
            self._note("slip: nothing is held; no effect")
            return
        # a contact takes the larger friction of its two geoms: lower the fingers' as well as the object's
        geoms = set().union(*(state.object_geoms(n) for n in (*held, *robot.FINGER_BODIES)))
        for g in geoms:
            self._saved_friction[g] = env.model.geom_friction[g].copy()
            env.model.geom_friction[g] *= self.slip.friction_scale
        self._pending.append(_Pending("slip_end", env.time + self.slip.seconds))
        self._note(f"slip: friction of {', '.join(held)} x{self.slip.friction_scale} for {self.slip.seconds} s")

    def _slip_end(self) -> None:
        for g, friction in self._saved_friction.items():
            self.inner.model.geom_friction[g] = friction
        self._saved_friction.clear()
        self._note("slip: friction restored")
