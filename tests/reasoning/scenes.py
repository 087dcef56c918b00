"""Hand-built InstancesArtifact fixtures: plausible segment descriptors of the twelve task scenes."""

from __future__ import annotations

from omnimanip_cli.artifacts.models import Instance, InstancesArtifact

DISTRACTORS = {
    "block": ((0.05, 0.04, 0.05), False),
    "can": ((0.06, 0.06, 0.10), False),
    "ball": ((0.056, 0.056, 0.056), False),
    "bottle": ((0.05, 0.05, 0.16), False),
    "bowl": ((0.10, 0.10, 0.04), True),
}


def instance(iid: int, extents: tuple[float, float, float], color: str, open_top: bool,
             xy: tuple[float, float] = (0.5, 0.0), z0: float = 0.0, label: str | None = None) -> Instance:
    """An instance standing at ``xy`` with its bottom at ``z0`` (table top at z = 0)."""
    long, short, h = extents
    x, y = xy
    return Instance(
        id=iid, label=label, point_count=800, center=[x, y, z0 + h / 2],
        bbox_min=[x - long / 2, y - short / 2, z0], bbox_max=[x + long / 2, y + short / 2, z0 + h],
        extents=list(extents), height=h, aspect=h / long, open_top=open_top,
        mean_color=[0.5, 0.5, 0.5], color_name=color,
    )


def distractor(iid: int, kind: str, color: str, xy: tuple[float, float]) -> Instance:
    extents, open_top = DISTRACTORS[kind]
    return instance(iid, extents, color, open_top, xy)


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
        scene(distractor(1, "bowl", "green", p[0]), instance(2, (0.21, 0.10, 0.15), "white", False, p[1]),
              instance(3, (0.093, 0.093, 0.061), "blue", True, p[2]), distractor(4, "can", "red", p[3])),
        [("grasp", None, "teapot", "handle"), ("pour", "teapot", "cup", None)],
        {"teapot": 2, "cup": 3})
    out["insert_flower"] = (
        "insert the flower into the vase",
        scene(instance(1, (0.09, 0.09, 0.20), "blue", True, p[0]), distractor(2, "bottle", "green", p[1]),
              instance(3, (0.22, 0.05, 0.04), "red", False, p[2])),
        [("grasp", None, "flower", "stem"), ("insert", "flower", "vase", None)],
        {"flower": 3, "vase": 1})
    out["insert_pen"] = (
        "insert the pen into the holder",
        scene(instance(1, (0.14, 0.012, 0.012), "dark", False, p[0]), distractor(2, "can", "red", p[1]),
              instance(3, (0.035, 0.035, 0.079), "grey", True, p[2]), distractor(4, "bowl", "yellow", p[3])),
        [("grasp", None, "pen", None), ("insert", "pen", "holder", None)],
        {"pen": 1, "holder": 3})
    out["recycle_battery"] = (
        "recycle the battery",
        scene(distractor(1, "can", "red", p[0]), instance(2, (0.05, 0.016, 0.016), "green", False, p[1]),
              distractor(3, "block", "yellow", p[2]), instance(4, (0.20, 0.15, 0.16), "blue", True, p[3])),
        [("grasp", None, "battery", None), ("place", "battery", "recycling bin", None)],
        {"battery": 2, "recycling bin": 4})
    dish = instance(2, (0.16, 0.16, 0.018), "blue", False, p[1])
    out["pick_cup_on_dish"] = (
        "pick up the cup on the dish",
        # two cups: only the one standing on the dish is the task's
        scene(instance(1, (0.085, 0.06, 0.08), "white", True, p[0]), dish,
              instance(3, (0.085, 0.06, 0.08), "white", True, p[1], z0=0.018), distractor(4, "ball", "red", p[3])),
        [("grasp", None, "cup", None), ("lift", "cup", "dish", None)],
        {"cup": 3, "dish": 2})
    out["fit_lid"] = (
        "fit the lid onto the teapot",
        scene(instance(1, (0.20, 0.12, 0.13), "white", True, p[0]),
              instance(2, (0.08, 0.08, 0.03), "white", False, p[1]),
              distractor(3, "bowl", "teal", p[2])),
        [("grasp", None, "lid", "knob"), ("fit", "lid", "teapot", None)],
        {"lid": 2, "teapot": 1})
    cabinet = (0.30, 0.25, 0.22)
    out["open_drawer"] = (
        "open the drawer",
        scene(distractor(1, "ball", "red", p[0]), instance(2, cabinet, "brown", False, p[1])),
        [("grasp", None, "drawer", "handle"), ("pull", None, "drawer", "handle")],
        {"drawer": 2})
    out["close_drawer"] = (
        "close the drawer",
        scene(instance(1, cabinet, "brown", False, p[1]), distractor(2, "block", "green", p[0]),
              distractor(3, "can", "blue", p[2])),
        [("push", None, "drawer", "handle")],
        {"drawer": 1})
    out["hammer_button"] = (
        "hammer the button",
        scene(instance(1, (0.07, 0.07, 0.04), "red", False, p[0]),
              instance(2, (0.25, 0.08, 0.03), "brown", False, p[1]),
              distractor(3, "bottle", "purple", p[2])),
        [("grasp", None, "hammer", "handle"), ("hammer", "hammer", "button", None)],
        {"hammer": 2, "button": 1})
    out["press_red_button"] = (
        "press the red button",
        # a red ball too: colour alone does not make a button
        scene(instance(1, (0.09, 0.09, 0.063), "purple", False, p[0]),
              instance(2, (0.074, 0.074, 0.055), "red", False, p[1]),
              distractor(3, "ball", "red", p[2])),
        [("press", None, "red button", "top")],
        {"red button": 2})
    out["close_laptop"] = (
        "close the lid of the laptop",
        scene(distractor(1, "can", "green", p[0]), instance(2, (0.32, 0.24, 0.22), "grey", False, p[1])),
        [("push", None, "laptop", "lid")],
        {"laptop": 2})
    out["open_jar"] = (
        "open the jar",
        scene(distractor(1, "can", "red", p[0]), instance(2, (0.09, 0.09, 0.12), "orange", False, p[1]),
              distractor(3, "block", "blue", p[2])),
        [("grasp", None, "jar", "lid"), ("rotate", None, "jar", "lid")],
        {"jar": 2})
    return out
