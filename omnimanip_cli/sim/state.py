"""Read-only accessors on the simulator state, for task predicates and scripted oracles.

Success predicates receive a :class:`SimState` and must decide from it alone (poses, joint values,
contacts). Names follow the convention of ``objects.py``: object root body ``<object>``, parts
``<object>/<part>`` (sites), joints ``<object>/<joint>``.
"""

from __future__ import annotations

from functools import cached_property

import mujoco
import numpy as np

from omnimanip_cli.geometry.transforms import pose, quat_from_matrix
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.errors import SimError


class SimState:
    """A view on (model, data) of the running scene; cheap to create, never copies."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model = model
        self.data = data

    # -- ids ------------------------------------------------------------------------------
    def _id(self, kind: mujoco.mjtObj, name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise SimError(f"no {kind.name.removeprefix('mjOBJ_').lower()} named {name!r} in the scene")
        return i

    def has_body(self, name: str) -> bool:
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0

    # -- poses ----------------------------------------------------------------------------
    def body_pose(self, name: str) -> np.ndarray:
        i = self._id(mujoco.mjtObj.mjOBJ_BODY, name)
        return pose(self.data.xmat[i].reshape(3, 3), self.data.xpos[i])

    def site_pose(self, name: str) -> np.ndarray:
        i = self._id(mujoco.mjtObj.mjOBJ_SITE, name)
        return pose(self.data.site_xmat[i].reshape(3, 3), self.data.site_xpos[i])

    def object_pose(self, obj: str) -> np.ndarray:
        """Canonical frame of an object in the world (its root body frame)."""
        return self.body_pose(obj)

    def part_pose(self, obj: str, part: str) -> np.ndarray:
        """Frame of the named part ``<obj>/<part>`` (a site) in the world."""
        return self.site_pose(f"{obj}/{part}")

    def part_position(self, obj: str, part: str) -> np.ndarray:
        return self.part_pose(obj, part)[:3, 3]

    def body_velocity(self, name: str) -> np.ndarray:
        """Linear velocity (world) of a body's origin."""
        i = self._id(mujoco.mjtObj.mjOBJ_BODY, name)
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, i, vel, 0)
        return vel[3:]

    # -- joints ---------------------------------------------------------------------------
    def joint_value(self, name: str) -> float:
        """Position of a hinge (rad) or slide (m) joint."""
        i = self._id(mujoco.mjtObj.mjOBJ_JOINT, name)
        return float(self.data.qpos[self.model.jnt_qposadr[i]])

    def joint_range(self, name: str) -> tuple[float, float]:
        i = self._id(mujoco.mjtObj.mjOBJ_JOINT, name)
        lo, hi = self.model.jnt_range[i]
        return float(lo), float(hi)

    def set_joint_value(self, name: str, value: float) -> None:
        """For tests and scene setup: write a joint position (call ``forward`` afterwards)."""
        i = self._id(mujoco.mjtObj.mjOBJ_JOINT, name)
        self.data.qpos[self.model.jnt_qposadr[i]] = value

    def set_object_pose(self, obj: str, T: np.ndarray) -> None:
        """For tests and scene setup: teleport a free object (call ``forward`` afterwards)."""
        i = self._id(mujoco.mjtObj.mjOBJ_JOINT, f"{obj}/free")
        a, v = self.model.jnt_qposadr[i], self.model.jnt_dofadr[i]
        self.data.qpos[a:a + 3] = T[:3, 3]
        self.data.qpos[a + 3:a + 7] = quat_from_matrix(T[:3, :3])
        self.data.qvel[v:v + 6] = 0.0

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    # -- robot ----------------------------------------------------------------------------
    def tcp_pose(self) -> np.ndarray:
        return self.site_pose(robot.TCP_SITE)

    def gripper_opening(self) -> float:
        """0 closed .. 1 fully open (4 cm per finger)."""
        return float(np.clip(self.joint_value(robot.FINGER_JOINTS[0]) / robot.FINGER_TRAVEL, 0.0, 1.0))

    def arm_q(self) -> np.ndarray:
        return np.array([self.joint_value(j) for j in robot.ARM_JOINTS])

    # -- contacts -------------------------------------------------------------------------
    @cached_property
    def _root_of_body(self) -> np.ndarray:
        return np.asarray(self.model.body_rootid)

    def _body_subtree(self, name: str) -> set[int]:
        """Body ids of ``name`` and all its descendants."""
        root = self._id(mujoco.mjtObj.mjOBJ_BODY, name)
        ids = {root}
        for b in range(root + 1, self.model.nbody):
            if self.model.body_parentid[b] in ids:
                ids.add(b)
        return ids

    def object_geoms(self, obj: str) -> set[int]:
        """Geom ids of an object including its articulated children."""
        bodies = self._body_subtree(obj)
        return {g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] in bodies}

    def geoms_named(self, *names: str) -> set[int]:
        return {self._id(mujoco.mjtObj.mjOBJ_GEOM, n) for n in names}

    def contact_pairs(self) -> list[tuple[int, int]]:
        """Geom id pairs of the active contacts."""
        return [(int(c.geom1), int(c.geom2)) for c in self.data.contact[: self.data.ncon]]

    def touching(self, geoms_a: set[int], geoms_b: set[int]) -> bool:
        for g1, g2 in self.contact_pairs():
            if (g1 in geoms_a and g2 in geoms_b) or (g1 in geoms_b and g2 in geoms_a):
                return True
        return False

    def objects_touching(self, obj_a: str, obj_b: str) -> bool:
        return self.touching(self.object_geoms(obj_a), self.object_geoms(obj_b))

    def fingers_touching(self, obj: str) -> tuple[bool, bool]:
        """Whether the left and the right finger (pad or core) touch ``obj``."""
        geoms = self.object_geoms(obj)
        left = self.object_geoms(robot.FINGER_BODIES[0])
        right = self.object_geoms(robot.FINGER_BODIES[1])
        return self.touching(left, geoms), self.touching(right, geoms)

    def robot_touching(self, obj: str) -> bool:
        return self.touching(self.object_geoms(robot.BASE_BODY), self.object_geoms(obj))

    def is_grasped(self, obj: str) -> bool:
        """Both fingers touch the object: it is held between them."""
        left, right = self.fingers_touching(obj)
        return left and right

    def is_released(self, obj: str) -> bool:
        """No part of the robot touches the object."""
        return not self.robot_touching(obj)
