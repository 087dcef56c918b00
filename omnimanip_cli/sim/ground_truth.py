"""Ground truth of a running scene: object poses, canonical frames, named parts, meshes, labels.

Privileged: read by scripted oracles, by ``sim capture`` (RUN/sim/ground_truth.json) and by
benchmarks; never by the default pipeline. Mask label ``i + 1`` is ``scene.objects[i]``; 0 is the
background (table, floor, robot).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import trimesh

from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.state import SimState
from omnimanip_cli.sim.tasks.base import TaskScene

if TYPE_CHECKING:
    from omnimanip_cli.sim.tasks.base import Task

SCHEMA = "omnimanip/sim_ground_truth"


def geom_labels(model: mujoco.MjModel, scene: TaskScene) -> np.ndarray:
    """Label per geom id: 1 + index of the object owning it, 0 for everything else."""
    labels = np.zeros(model.ngeom, dtype=np.int32)
    state = SimState(model, mujoco.MjData(model))
    for i, obj in enumerate(scene.objects):
        for g in state.object_geoms(obj.name):
            labels[g] = i + 1
    return labels


def _geom_mesh(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> trimesh.Trimesh | None:
    kind, size = int(model.geom_type[g]), model.geom_size[g]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        mesh = trimesh.creation.box(extents=2.0 * size)
    elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        mesh = trimesh.creation.cylinder(radius=size[0], height=2.0 * size[1], sections=32)
    elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        mesh = trimesh.creation.capsule(radius=size[0], height=2.0 * size[1], count=[16, 16])
    elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale(size)
    else:
        return None
    T = np.eye(4)
    T[:3, :3] = data.geom_xmat[g].reshape(3, 3)
    T[:3, 3] = data.geom_xpos[g]
    mesh.apply_transform(T)
    return mesh


class GroundTruth:
    """Live privileged view of the scene (poses are read from the state at call time)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, scene: TaskScene, task: Task) -> None:
        self.model, self.data, self.scene, self.task = model, data, scene, task
        self.state = SimState(model, data)

    # -- accessors for oracles ----------------------------------------------------------------
    @property
    def params(self) -> dict[str, Any]:
        return self.scene.params

    def object_pose(self, name: str) -> np.ndarray:
        """T_world_canonical of an object (its root body frame)."""
        return self.state.object_pose(name)

    def part_pose(self, obj: str, part: str) -> np.ndarray:
        return self.state.part_pose(obj, part)

    def part_position(self, obj: str, part: str) -> np.ndarray:
        return self.state.part_position(obj, part)

    def part_names(self, obj: str) -> list[str]:
        """Parts (sites) of an object, without the ``<obj>/`` prefix."""
        prefix = obj + "/"
        names = [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_SITE, i) for i in range(self.model.nsite)]
        return [n[len(prefix):] for n in names if n and n.startswith(prefix)]

    def joint_names(self, obj: str) -> list[str]:
        """Non-free joints of an object (articulations), full names."""
        prefix = obj + "/"
        out = []
        for j in range(self.model.njnt):
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)
            if name and name.startswith(prefix) and self.model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE:
                out.append(name)
        return out

    def joint_value(self, name: str) -> float:
        return self.state.joint_value(name)

    def mesh(self, obj: str) -> trimesh.Trimesh:
        """The object's collision geometry as one triangle mesh in the world frame."""
        parts = [m for g in sorted(self.state.object_geoms(obj)) if (m := _geom_mesh(self.model, self.data, g))]
        return trimesh.util.concatenate(parts)

    def labels(self) -> dict[int, str]:
        return {i + 1: obj.name for i, obj in enumerate(self.scene.objects)}

    # -- serialisation ------------------------------------------------------------------------
    def to_json(self, mesh_files: dict[str, str] | None = None) -> dict[str, Any]:
        objects = []
        for i, obj in enumerate(self.scene.objects):
            joints = {}
            for j in self.joint_names(obj.name):
                lo, hi = self.state.joint_range(j)
                joints[j[len(obj.name) + 1:]] = {"value": self.joint_value(j), "range": [lo, hi]}
            objects.append(
                {
                    "name": obj.name,
                    "role": obj.role,
                    "kind": obj.kind,
                    "label": i + 1,
                    "T_world_object": self.object_pose(obj.name).tolist(),
                    "canonical_frame": {
                        "T_world_canonical": self.object_pose(obj.name).tolist(),
                        "origin": "bottom centre",
                        "up_axis": "z",
                        "extents": list(obj.extents),
                        "symmetry": obj.symmetry,
                    },
                    "parts": {p: {"T_world_part": self.part_pose(obj.name, p).tolist()}
                              for p in self.part_names(obj.name)},
                    "joints": joints,
                    "mesh": (mesh_files or {}).get(obj.name),
                }
            )
        return {
            "schema": SCHEMA,
            "version": 1,
            "task": self.task.id,
            "instruction": self.task.instruction,
            "expected_stages": [{"action": a, "active": act, "passive": pas}
                                for a, act, pas in self.task.expected_stages],
            "objects": objects,
            "mask_labels": {str(k): v for k, v in self.labels().items()},
            "robot": {
                "T_world_tcp": self.state.tcp_pose().tolist(),
                "gripper_opening": self.state.gripper_opening(),
                "arm_q": self.state.arm_q().tolist(),
                "tcp_site": robot.TCP_SITE,
            },
            "table_top_z": 0.0,
        }
