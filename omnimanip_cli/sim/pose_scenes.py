"""Eval-only scenes whose objects do not stand upright, so that an up-axis error can be measured.

Every object of the twelve tasks stands upright: its canonical z is the world's z, and a pipeline that
takes up from the table normal scores 0 there by construction. ``non_upright`` is the cup-on-dish task
(same instruction, predicate and oracle) with two or three extra objects that do not stand upright,
drawn per seed from: a bottle or a can lying on its side, a cup or a bowl upside down, a box tilted
onto a support block. Their ground-truth canonical frame is their body frame as the physics left it,
so "up" is the object's own up (a bottle's neck, a cup's opening), wherever it points.

These scenes are not registered as tasks (``sim list`` and ``--tasks all`` stay the twelve); the
perception eval asks for them by id (``--tasks non_upright``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from omnimanip_cli.geometry.transforms import quat_from_matrix, rot_x, rot_y, rot_z
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, Body, SceneObject, cup, distractor
from omnimanip_cli.sim.tasks.base import Task, TaskScene
from omnimanip_cli.sim.tasks.pick_cup_on_dish import PickCupOnDish

NON_UPRIGHT_KINDS = ("bottle_on_side", "can_on_side", "cup_upside_down", "bowl_upside_down", "box_tilted")
TILT_DEG = 20.0


def _quat(R: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in quat_from_matrix(R))


def _lying(kind: str, name: str, scale: float, rgba: tuple, yaw: float, xy: tuple[float, float]
           ) -> tuple[SceneObject, float]:
    """A bottle or can turned onto its side (its z along the world's horizontal), resting on the table."""
    body, extents, radius = distractor(kind, name, scale, rgba)
    R = rot_z(yaw) @ rot_y(np.pi / 2.0)
    body.pos, body.quat = (xy[0], xy[1], extents[0] / 2.0 + 0.001), _quat(R)
    return SceneObject(name, "distractor", kind, body, extents, "z"), 0.5 * extents[2] + 0.005


def _upside_down(kind: str, name: str, scale: float, rgba: tuple, yaw: float, xy: tuple[float, float]
                 ) -> tuple[SceneObject, float]:
    """A cup (with its handle) or a bowl turned upside down: its canonical z points at the table."""
    if kind == "cup":
        body, dims = cup(name, scale, rgba)
        extents, symmetry = (2 * dims["outer_radius"] + 0.03 * scale, 2 * dims["outer_radius"], dims["height"]), "none"
    else:
        body, extents, _ = distractor(kind, name, scale, rgba)
        symmetry = "z"
    R = rot_z(yaw) @ rot_x(np.pi)
    body.pos, body.quat = (xy[0], xy[1], extents[2] + 0.001), _quat(R)
    return SceneObject(name, "distractor", kind, body, extents, symmetry), 0.5 * max(extents[:2]) + 0.005


def _tilted_box(name: str, scale: float, rgba: tuple, yaw: float, xy: tuple[float, float]
                ) -> tuple[list[SceneObject], float]:
    """A box tilted by TILT_DEG about its y axis, its low edge on the table and its bottom resting on a
    small support block (upright) under its raised end."""
    a, b, c = 0.05 * scale, 0.03 * scale, 0.02 * scale  # half extents
    theta = np.radians(TILT_DEG)
    box = Body(name, free=True)
    box.box("body", (a, b, c), (0, 0, c), rgba=rgba, density=500.0)
    R_yaw = rot_z(yaw)
    origin = np.array([xy[0], xy[1], 0.0]) + R_yaw @ np.array([0.0, 0.0, a * np.sin(theta) + 0.001])
    box.pos, box.quat = tuple(origin), _quat(R_yaw @ rot_y(-theta))
    # the support's top meets the box's bottom face at 0.6 a along it
    support_name = f"{name}_support"
    top = 1.6 * a * np.sin(theta)
    support = Body(support_name, free=True)
    hs = (0.012, 0.8 * b, top / 2.0)
    support.box("body", hs, (0, 0, hs[2]), rgba=COLORS["grey"], density=800.0)
    at = origin + R_yaw @ np.array([0.6 * a * np.cos(theta), 0.0, 0.0])
    support.pos, support.quat = (float(at[0]), float(at[1]), 0.0), _quat(R_yaw)
    objects = [SceneObject(name, "distractor", "block", box, (2 * a, 2 * b, 2 * c), "z2"),
               SceneObject(support_name, "distractor", "block", support, tuple(2 * np.asarray(hs)), "z2")]
    return objects, a + 0.01


class NonUprightScene(PickCupOnDish):
    """"pick up the cup on the dish" among objects lying on their side, upside down or tilted."""

    id = "non_upright"

    def build(self, rng: np.random.Generator) -> TaskScene:
        scene = super().build(rng)
        layout = Layout(rng)
        p = scene.params
        layout.reserve((p["dish"]["x"], p["dish"]["y"]), max(p["dish"]["radius"] + 0.01, 0.11))
        for d in p["distractors"]:
            layout.reserve((d["x"], d["y"]), 0.045)
        count = int(rng.integers(2, 4))
        kinds = [str(k) for k in rng.choice(NON_UPRIGHT_KINDS, size=count, replace=False)]
        added: list[dict[str, Any]] = []
        colors = [c for c in COLORS if c not in ("white", "blue")]
        for kind in kinds:
            scale, color, yaw = sample_scale(rng, 0.1), str(rng.choice(colors)), float(rng.uniform(-np.pi, np.pi))
            radius = 0.09 if kind == "box_tilted" else 0.07
            try:
                spot = layout.place(radius)
            except Exception:  # a full table: fewer extra objects, at least one
                if added:
                    break
                raise
            xy, rgba = (spot.x, spot.y), COLORS[color]
            if kind in ("bottle_on_side", "can_on_side"):
                obj, _ = _lying(kind.split("_")[0], kind, scale, rgba, yaw, xy)
                scene.objects.append(obj)
            elif kind in ("cup_upside_down", "bowl_upside_down"):
                obj, _ = _upside_down(kind.split("_")[0], kind, scale, rgba, yaw, xy)
                scene.objects.append(obj)
            else:
                objs, _ = _tilted_box(kind, scale, rgba, yaw, xy)
                scene.objects.extend(objs)
            added.append({"kind": kind, "x": spot.x, "y": spot.y, "yaw": yaw, "scale": scale, "color": color})
        p["non_upright"] = added
        return scene


EVAL_SCENES: dict[str, type[Task]] = {NonUprightScene.id: NonUprightScene}


def eval_scene(scene_id: str) -> Task:
    """An eval-only scene by id (KeyError naming the known ones otherwise)."""
    if scene_id not in EVAL_SCENES:
        raise KeyError(f"unknown eval scene {scene_id!r}; known: {', '.join(EVAL_SCENES)}")
    return EVAL_SCENES[scene_id]()
