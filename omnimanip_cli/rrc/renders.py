"""Rendering a candidate's outcome: the perceived scene with the active object (or the gripper's hand) placed
where the constraint puts it, from a primary view (the observing camera) and an orthogonal one (turned 90
degrees about the vertical through the passive object), each with the labelled grid for a VLM."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.camera import look_at
from omnimanip_cli.reasoning.primitives.scene import PerceivedScene
from omnimanip_cli.reasoning.visual.grid import CartesianGrid
from omnimanip_cli.render.scene import PerceivedScene as RenderScene
from omnimanip_cli.robot.hand import hand_mesh

GRIPPER = "__gripper__"


class OutcomeRenderer:
    def __init__(self, scene: PerceivedScene, camera: CameraFrame, grid_rows: int = 8) -> None:
        self.camera = camera
        self.grid_rows = grid_rows
        self.render_scene = RenderScene(scene.plane_normal, scene.plane_offset)
        for o in (*scene.obstacles.values(), *scene.objects.values()):
            self.render_scene.add(o.label, o.vertices, o.faces, o.T_world_canon, rgb=o.rgb)
        v, f = hand_mesh(1.0)
        self.render_scene.add(GRIPPER, v, f, np.eye(4) @ _hidden(), rgb=(0.25, 0.25, 0.28))
        self.home = {o.label: o.T_world_canon.copy() for o in (*scene.obstacles.values(), *scene.objects.values())}

    def views(self, focus: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(name, K, T_world_cam) of the primary and the orthogonal view, both looking at ``focus``."""
        cam = self.camera
        T0 = np.asarray(cam.T_world_cam, float)
        eye = T0[:3, 3]
        rel = eye - focus
        c, s = np.cos(np.pi / 2), np.sin(np.pi / 2)
        rel90 = np.array([c * rel[0] - s * rel[1], s * rel[0] + c * rel[1], rel[2]])
        return [("primary", cam.K, look_at(eye, focus)), ("orthogonal", cam.K, look_at(focus + rel90, focus))]

    def render(self, active: str | None, T_active: np.ndarray, focus: np.ndarray) -> dict[str, np.ndarray]:
        """Images of the outcome with the grid drawn, keyed by view name; the scene is reset afterwards."""
        name = active if active is not None else GRIPPER
        self.render_scene.set_pose(name, T_active)
        out = {}
        grid = CartesianGrid(self.camera.width, self.camera.height, self.grid_rows, self.grid_rows)
        try:
            for view, K, T in self.views(focus):
                r = self.render_scene.render(K, T, self.camera.width, self.camera.height)
                out[view] = grid.draw(r.rgb)
        finally:
            self.render_scene.set_pose(name, self.home.get(name, _hidden()))
        return out

    def close(self) -> None:
        self.render_scene.close()


def _hidden() -> np.ndarray:
    """A pose far below the table: the hand is in the scene only when an outcome places it."""
    T = np.eye(4)
    T[2, 3] = -10.0
    return T
