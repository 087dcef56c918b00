"""Hand-built InstancesArtifact fixtures: segment descriptors of the twelve task scenes.

Sizes are what the geometric segmenter measures on the simulated suite at 45 degrees elevation
(typical values over seeds 100-109, written out by hand): partial single-view clouds, so a cabinet
with its drawer out is longer and looks open-topped, a laptop or hammer may show an open top, and a
cavity's far wall is lost (the recycling bin measures 9 cm tall)."""

from __future__ import annotations

from omnimanip_cli.artifacts.models import Instance, InstancesArtifact

DISTRACTORS = {
    "block": ((0.05, 0.04, 0.05), False),
    "can": ((0.06, 0.06, 0.10), False),
    "ball": ((0.055, 0.05, 0.056), False),
    "bottle": ((0.05, 0.045, 0.16), False),
    "bowl": ((0.10, 0.10, 0.04), True),
}
# measured task objects (45 deg): extents (long, short, height), open top
MEASURED = {
    "teapot": ((0.20, 0.10, 0.13), False),
    "teapot without lid": ((0.20, 0.10, 0.13), True),
    "wide cup": ((0.10, 0.10, 0.065), True),       # pour_tea
    "mug": ((0.08, 0.06, 0.09), True),             # pick_cup_on_dish (handle lengthens it)
    "dish": ((0.16, 0.16, 0.021), True),           # its rim reads as an open top
    "vase": ((0.065, 0.065, 0.12), True),
    "flower": ((0.24, 0.03, 0.035), False),
    "flower stem": ((0.213, 0.008, 0.023), False),  # the head segmented apart
    "pen": ((0.15, 0.014, 0.014), False),
    "holder": ((0.038, 0.037, 0.085), True),
    "battery": ((0.053, 0.026, 0.017), False),
    "bin": ((0.17, 0.15, 0.09), True),
    "lid": ((0.085, 0.085, 0.04), False),
    "cabinet": ((0.35, 0.28, 0.20), False),
    "cabinet, drawer out": ((0.55, 0.30, 0.22), True),
    "hammer": ((0.22, 0.08, 0.03), False),
    "hammer handle": ((0.173, 0.022, 0.016), False),  # the head segmented apart
    "button": ((0.08, 0.078, 0.058), False),
    "laptop": ((0.32, 0.30, 0.23), True),
    "jar": ((0.09, 0.088, 0.15), False),
}


def instance(iid: int, extents: tuple[float, float, float], color: str, open_top: bool,
             xy: tuple[float, float] = (0.5, 0.0), z0: float = 0.0, label: str | None = None,
             depth_estimated: bool = False) -> Instance:
    """An instance standing at ``xy`` with its bottom at ``z0`` (table top at z = 0)."""
    long, short, h = extents
    x, y = xy
    return Instance(
        id=iid, label=label, point_count=800, center=[x, y, z0 + h / 2],
        bbox_min=[x - long / 2, y - short / 2, z0], bbox_max=[x + long / 2, y + short / 2, z0 + h],
        extents=list(extents), height=h, aspect=h / long, open_top=open_top,
        mean_color=[0.5, 0.5, 0.5], color_name=color, depth_estimated=depth_estimated,
    )


def distractor(iid: int, kind: str, color: str, xy: tuple[float, float]) -> Instance:
    extents, open_top = DISTRACTORS[kind]
    return instance(iid, extents, color, open_top, xy)


def measured(iid: int, kind: str, color: str, xy: tuple[float, float] = (0.5, 0.0), z0: float = 0.0) -> Instance:
    extents, open_top = MEASURED[kind]
    return instance(iid, extents, color, open_top, xy, z0)


def scene(*instances: Instance) -> InstancesArtifact:
    return InstancesArtifact(backend="test", instances=list(instances))


def _positions() -> list[tuple[float, float]]:
    return [(0.40, -0.20), (0.55, 0.15), (0.65, -0.05), (0.45, 0.25), (0.35, 0.05)]


# task id -> (instruction, scene, expected stages as (action, active, passive, part), expected label -> id)
def task_scenes() -> dict[str, tuple[str, InstancesArtifact, list[tuple], dict[str, int]]]:
    p = _positions()
    out = {}
    out["pour_tea"] = (
        "pour tea into the cup",
        # sizes as the suite builds them (sim/tasks/pour_tea at seed 0): a wide cup beside a bowl
        scene(distractor(1, "bowl", "green", p[0]), measured(2, "teapot", "white", p[1]),
              measured(3, "wide cup", "blue", p[2]), distractor(4, "can", "red", p[3])),
        [("grasp", None, "teapot", "handle"), ("pour", "teapot", "cup", None)],
        {"teapot": 2, "cup": 3})
    out["insert_flower"] = (
        "insert the flower into the vase",
        scene(measured(1, "vase", "blue", p[0]), distractor(2, "bottle", "green", p[1]),
              measured(3, "flower", "red", p[2])),
        [("grasp", None, "flower", "stem"), ("insert", "flower", "vase", None)],
        {"flower": 3, "vase": 1})
    out["insert_pen"] = (
        "insert the pen into the holder",
        scene(measured(1, "pen", "dark", p[0]), distractor(2, "can", "red", p[1]),
              measured(3, "holder", "grey", p[2]), distractor(4, "bowl", "yellow", p[3])),
        [("grasp", None, "pen", None), ("insert", "pen", "holder", None)],
        {"pen": 1, "holder": 3})
    out["recycle_battery"] = (
        "recycle the battery",
        scene(distractor(1, "can", "red", p[0]), measured(2, "battery", "green", p[1]),
              distractor(3, "block", "yellow", p[2]), measured(4, "bin", "blue", p[3])),
        [("grasp", None, "battery", None), ("place", "battery", "recycling bin", None)],
        {"battery": 2, "recycling bin": 4})
    dish = measured(2, "dish", "blue", p[1])
    out["pick_cup_on_dish"] = (
        "pick up the cup on the dish",
        # two cups: only the one standing on the dish is the task's
        scene(measured(1, "mug", "white", p[0]), dish,
              measured(3, "mug", "white", p[1], z0=0.018), distractor(4, "ball", "red", p[3])),
        [("grasp", None, "cup", None), ("lift", "cup", "dish", None)],
        {"cup": 3, "dish": 2})
    out["fit_lid"] = (
        "fit the lid onto the teapot",
        scene(measured(1, "teapot without lid", "white", p[0]),
              measured(2, "lid", "white", p[1]),
              distractor(3, "bowl", "teal", p[2])),
        [("grasp", None, "lid", "knob"), ("fit", "lid", "teapot", None)],
        {"lid": 2, "teapot": 1})
    out["open_drawer"] = (
        "open the drawer",
        scene(distractor(1, "ball", "red", p[0]), measured(2, "cabinet", "grey", p[1])),
        [("grasp", None, "drawer", "handle"), ("pull", None, "drawer", "handle")],
        {"drawer": 2})
    out["close_drawer"] = (
        "close the drawer",
        scene(measured(1, "cabinet, drawer out", "grey", p[1]), distractor(2, "block", "green", p[0]),
              distractor(3, "can", "blue", p[2])),
        [("push", None, "drawer", "handle")],
        {"drawer": 1})
    out["hammer_button"] = (
        "hammer the button",
        scene(measured(1, "button", "red", p[0]),
              measured(2, "hammer", "brown", p[1]),
              distractor(3, "bottle", "purple", p[2])),
        [("grasp", None, "hammer", "handle"), ("hammer", "hammer", "button", None)],
        {"hammer": 2, "button": 1})
    out["press_red_button"] = (
        "press the red button",
        # a red ball too: colour alone does not make a button
        scene(measured(1, "button", "purple", p[0]),
              measured(2, "button", "red", p[1]),
              distractor(3, "ball", "red", p[2])),
        [("press", None, "red button", "top")],
        {"red button": 2})
    out["close_laptop"] = (
        "close the lid of the laptop",
        scene(distractor(1, "can", "green", p[0]), measured(2, "laptop", "grey", p[1])),
        [("push", None, "laptop", "lid")],
        {"laptop": 2})
    out["open_jar"] = (
        "open the jar",
        scene(distractor(1, "can", "red", p[0]), measured(2, "jar", "orange", p[1]),
              distractor(3, "block", "blue", p[2])),
        [("grasp", None, "jar", "lid"), ("rotate", None, "jar", "lid")],
        {"jar": 2})
    return out
