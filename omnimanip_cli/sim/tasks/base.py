"""The Task base class every simulated task implements, and the scene description it returns.

A task is one module in ``omnimanip_cli/sim/tasks/`` holding one ``Task`` subclass decorated with
``@register_task``. It knows nothing of the pipeline: it builds a scene from a random generator,
judges success from the simulator state, and ships a privileged scripted policy (the oracle).

Three methods, all required::

    @register_task
    class PickCupOnDish(Task):
        id = "pick_cup_on_dish"                      # the TASKS.md id
        instruction = "pick up the cup on the dish"   # the TASKS.md instruction

        def build(self, rng: np.random.Generator) -> TaskScene:
            ...   # objects as objects.Body trees + the generated parameters (JSON-able)

        def success(self, state: SimState, scene: TaskScene) -> bool:
            ...   # from simulator state only (poses, joints, contacts), at episode end

        def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
            ...   # drive env with sim.scripted helpers reading gt; the runner judges success after

``build`` draws everything random from ``rng`` (same seed, same scene): positions and yaw with
``layout.Layout``, scale with ``layout.sample_scale`` (+-15 percent), one to three distractors with
:func:`add_distractors`. The camera azimuth jitter is drawn by the environment, not by the task.
``success`` may read ``scene.params`` for dimensions it generated (e.g. a bin's inner size).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from omnimanip_cli.sim.errors import SimError
from omnimanip_cli.sim.layout import Layout, sample_scale
from omnimanip_cli.sim.objects import COLORS, DISTRACTOR_KINDS, SceneObject, distractor, quat_z

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState


@dataclass
class TaskScene:
    """What a task puts in the world for one seed.

    objects: every object, task objects first; their ``body`` trees become MJCF.
    params: the generated parameters (positions, yaws, scales, dimensions, colours): JSON-able,
        written to RUN/sim/scene.json; a rebuild from the same seed must reproduce them exactly.
    initial_joints: joint name -> initial value for articulated objects (drawer 70-100 % open ...).
    extra_xml: extra MJCF per top-level section, e.g. ``{"equality": "...", "contact": "<pair .../>",
        "tendon": ..., "sensor": ..., "asset": ..., "worldbody": ...}``; rarely needed (the world
        builder already excludes a fixed base's contacts with its moving children).
    workspace_center: the point the third-person camera looks at (world, metres).
    episode_seconds: how long the runner lets physics settle after the oracle before judging.
    """

    objects: list[SceneObject]
    params: dict[str, Any]
    initial_joints: dict[str, float] = field(default_factory=dict)
    extra_xml: dict[str, str] = field(default_factory=dict)
    workspace_center: tuple[float, float, float] = (0.52, 0.0, 0.05)
    episode_seconds: float = 0.5

    def object(self, name: str) -> SceneObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(f"no object {name!r} in the scene; objects: {[o.name for o in self.objects]}")

    @property
    def task_objects(self) -> list[SceneObject]:
        return [o for o in self.objects if o.role == "task"]

    @property
    def distractors(self) -> list[SceneObject]:
        return [o for o in self.objects if o.role == "distractor"]


class Task(abc.ABC):
    """A task of the suite. Subclasses set ``id`` and ``instruction`` and implement three methods."""

    id: ClassVar[str]
    instruction: ClassVar[str]
    # The task's decomposition as (action, active object, passive object) per stage, with scene object
    # names; None as active = the gripper itself. Ground truth for benchmarks of a planner's choices.
    expected_stages: ClassVar[tuple[tuple[str, str | None, str | None], ...]] = ()

    @abc.abstractmethod
    def build(self, rng: np.random.Generator) -> TaskScene:
        """The scene for one seed; all randomness from ``rng``."""

    @abc.abstractmethod
    def success(self, state: SimState, scene: TaskScene) -> bool:
        """Whether the task is done, judged from the simulator state only."""

    @abc.abstractmethod
    def oracle(self, env: SimEnvironment, gt: GroundTruth) -> None:
        """A privileged scripted policy: reads ground truth, commands ``env``; must succeed >= 9/10 seeds."""

    def diagnostics(self, state: SimState, scene: TaskScene) -> dict[str, Any]:
        """Optional numbers behind the verdict (heights, angles), printed by ``sim oracle -v``."""
        return {}


_REGISTRY: dict[str, type[Task]] = {}


def register_task(cls: type[Task]) -> type[Task]:
    """Class decorator adding a task to the registry under ``cls.id``."""
    if not getattr(cls, "id", None) or not getattr(cls, "instruction", None) or not cls.expected_stages:
        raise TypeError(f"{cls.__name__}: a task needs class attributes 'id', 'instruction' and 'expected_stages'")
    other = _REGISTRY.get(cls.id)
    if other is not None and other.__qualname__ != cls.__qualname__:
        raise TypeError(f"task id {cls.id!r} registered twice ({other.__name__} and {cls.__name__})")
    _REGISTRY[cls.id] = cls
    return cls


def add_distractors(
    layout: Layout,
    rng: np.random.Generator,
    count: tuple[int, int] = (1, 3),
    kinds: tuple[str, ...] = DISTRACTOR_KINDS,
    avoid_colors: tuple[str, ...] = (),
) -> tuple[list[SceneObject], list[dict[str, Any]]]:
    """One to three distractors placed by ``layout``; returns (objects, their params for scene.json).

    Names are the kind (``block``), numbered when repeated (``block_2``). Place task objects in the
    layout first so distractors keep clear of them. When the table is too full for the drawn count,
    the ones that do not fit are left out (at least one must fit).
    """
    n = int(rng.integers(count[0], count[1] + 1))
    colors = [c for c in COLORS if c not in avoid_colors and c != "white"]
    objects, params = [], []
    used: dict[str, int] = {}
    for _ in range(n):
        kind = str(rng.choice(kinds))
        used[kind] = used.get(kind, 0) + 1
        name = kind if used[kind] == 1 else f"{kind}_{used[kind]}"
        scale = sample_scale(rng)
        color = str(rng.choice(colors))
        body, extents, radius = distractor(kind, name, scale, COLORS[color])
        try:
            spot = layout.place(radius)
        except SimError:
            if objects:
                break
            raise
        body.pos = (spot.x, spot.y, 0.0)
        body.quat = quat_z(spot.yaw)
        symmetry = "z" if kind in ("can", "ball", "bowl", "bottle") else "z2"
        objects.append(SceneObject(name, "distractor", kind, body, extents, symmetry))
        params.append({"name": name, "kind": kind, "scale": scale, "color": color,
                       "x": spot.x, "y": spot.y, "yaw": spot.yaw})
    return objects, params
