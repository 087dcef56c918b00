"""Rules matching on descriptors as the geometric segmenter measures them: robust for the right object
against the suite's distractors, and an honest "not in the scene" when the named object is absent."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import ObjectNotFound
from tests.reasoning.scenes import DISTRACTORS, distractor, instance, measured, scene, task_scenes

RULES = ReasonerConfig(backend="rules")
TASKS = task_scenes()
COLOURS = ["red", "green", "blue", "yellow", "white", "dark", "grey", "purple"]
SPOTS = [(0.30, -0.30), (0.30, 0.30), (0.70, -0.30), (0.70, 0.30), (0.25, 0.0), (0.75, 0.0), (0.5, 0.35),
         (0.5, -0.35)]


def _with_every_distractor(instances, colour_shift: int = 0):
    """The scene plus one of each distractor kind (fresh ids, their own spots)."""
    out = list(instances.instances)
    next_id = max(i.id for i in out) + 1
    for k, kind in enumerate(DISTRACTORS):
        out.append(distractor(next_id + k, kind, COLOURS[(k + colour_shift) % len(COLOURS)], SPOTS[k]))
    return scene(*out)


@pytest.mark.parametrize("shift", [0, 3])
@pytest.mark.parametrize("task", sorted(TASKS))
def test_right_objects_win_against_every_distractor(task: str, shift: int, tmp_path: Path) -> None:
    instruction, instances, stages, objects = TASKS[task]
    plan = plan_task(RULES, tmp_path, instruction, _with_every_distractor(instances, shift), {})
    assert [(s.action, s.active, s.passive, s.part) for s in plan.stages] == stages
    assert {o.label: o.instance_id for o in plan.objects} == objects


@pytest.mark.parametrize(("instruction", "kind", "label"), [
    ("close the drawer", "cabinet, drawer out", "drawer"),   # 55 cm long and open-topped with the drawer out
    ("open the drawer", "cabinet", "drawer"),
    ("close the lid of the laptop", "laptop", "laptop"),     # the gap under the lid reads as an open top
    ("insert the flower into the vase", "flower stem", "flower"),  # head segmented apart: a 8 mm stem
    ("hammer the button", "hammer handle", "hammer"),        # head segmented apart
])
def test_partial_measurements_still_match(instruction: str, kind: str, label: str, tmp_path: Path) -> None:
    others = {"insert the flower into the vase": [measured(2, "vase", "blue", (0.4, 0.2))],
              "hammer the button": [measured(2, "button", "red", (0.4, 0.2))]}.get(instruction, [])
    instances = scene(measured(1, kind, "grey"), *others, distractor(9, "ball", "red", (0.3, -0.2)),
                      distractor(8, "bowl", "dark", (0.6, 0.25)))
    plan = plan_task(RULES, tmp_path, instruction, instances, {})
    assert {o.label: o.instance_id for o in plan.objects}[label] == 1


@pytest.mark.parametrize("kind", sorted(DISTRACTORS))
def test_no_cup_no_match(kind: str, tmp_path: Path) -> None:
    # the pour scene without its cup: a block (or can, ball, bottle, bowl) is not taken for the cup
    instances = scene(measured(1, "teapot", "white", (0.4, 0.2)), distractor(2, kind, "white", (0.6, -0.1)))
    with pytest.raises(ObjectNotFound) as e:
        plan_task(RULES, tmp_path, "pour tea into the cup", instances, {})
    assert e.value.noun == "cup" and "limit 2" in str(e.value)


@pytest.mark.parametrize(("instruction", "noun", "keep"), [
    ("insert the pen into the holder", "holder", "pen"),
    ("insert the flower into the vase", "vase", "flower"),
    ("open the jar", "jar", None),
    ("press the button", "button", None),
    ("recycle the battery", "battery", "bin"),
    ("fit the lid onto the teapot", "lid", "teapot without lid"),
])
def test_absent_noun_fails_among_distractors(instruction: str, noun: str, keep: str | None, tmp_path: Path) -> None:
    # the task's other object (or a laptop, which is no jar or button), plus one of each distractor
    instances = _with_every_distractor(scene(measured(1, keep or "laptop", "grey", (0.5, 0.0))))
    with pytest.raises(ObjectNotFound) as e:
        plan_task(RULES, tmp_path, instruction, instances, {})
    assert e.value.noun == noun


def test_block_is_explained_away(tmp_path: Path) -> None:
    instances = scene(measured(1, "teapot", "white", (0.4, 0.2)), distractor(2, "block", "white", (0.6, -0.1)))
    with pytest.raises(ObjectNotFound, match="looks more like a block"):
        plan_task(RULES, tmp_path, "pour tea into the cup", instances, {})


def test_red_button_not_a_red_ball_or_block(tmp_path: Path) -> None:
    instances = scene(distractor(1, "ball", "red", (0.4, 0.2)), distractor(2, "block", "red", (0.6, -0.1)),
                      measured(3, "button", "red", (0.5, 0.0)), measured(4, "button", "green", (0.3, -0.2)))
    plan = plan_task(RULES, tmp_path, "press the red button", instances, {})
    assert [(o.label, o.instance_id) for o in plan.objects] == [("red button", 3)]
    with pytest.raises(ObjectNotFound, match="red button"):
        plan_task(RULES, tmp_path, "press the red button", scene(*instances.instances[:2], instances.instances[3]), {})


def _level(instances):
    """The same scene as a level camera sees it: no instance's top observable (open_top None)."""
    return scene(*[i.model_copy(update={"open_top": None}) for i in instances.instances])


@pytest.mark.parametrize("task", sorted(TASKS))
def test_an_unobservable_open_top_is_no_evidence(task: str, tmp_path: Path) -> None:
    instruction, instances, stages, objects = TASKS[task]
    plan = plan_task(RULES, tmp_path, instruction, _level(_with_every_distractor(instances)), {})
    assert {o.label: o.instance_id for o in plan.objects} == objects


def test_a_seen_closed_top_still_counts_against_a_cup(tmp_path: Path) -> None:
    cup = measured(2, "wide cup", "white", (0.6, -0.1)).model_copy(update={"open_top": False})
    from omnimanip_cli.reasoning.decompose import candidate_from_instance
    from omnimanip_cli.reasoning.rules.knowledge import load_knowledge
    from omnimanip_cli.reasoning.rules.matching import shape_cost

    kb = load_knowledge()
    unseen = candidate_from_instance(cup.model_copy(update={"open_top": None}))
    seen_open = candidate_from_instance(cup.model_copy(update={"open_top": True}))
    closed = candidate_from_instance(cup)
    cup_noun = kb.noun("cup")
    assert shape_cost(cup_noun, unseen) == shape_cost(cup_noun, seen_open) < shape_cost(cup_noun, closed)


# level view (0 deg), as segment measures it on tuning seeds 100-109: extents, open top, depth estimated
LEVEL_VIEW = {
    "dish edge-on": ((0.140, 0.050, 0.018), None, True),   # seen past the cup: its depth bounded by free space
    "mug": ((0.062, 0.026, 0.090), None, False),
    "holder": ((0.034, 0.034, 0.082), False, True),
    "bin": ((0.182, 0.160, 0.100), False, True),
    "battery": ((0.055, 0.027, 0.017), None, False),
    "block front": ((0.055, 0.026, 0.045), None, False),    # a block turned edge-on: one face wide
    "can": ((0.060, 0.060, 0.108), None, True),
    "ball": ((0.053, 0.053, 0.055), None, True),
    "bowl": ((0.088, 0.088, 0.034), None, True),
    "bottle": ((0.049, 0.049, 0.158), False, True),
}


def _level_view(iid: int, kind: str, colour: str, xy: tuple[float, float], z0: float = 0.0):
    extents, open_top, estimated = LEVEL_VIEW[kind]
    return instance(iid, extents, colour, open_top, xy, z0, depth_estimated=estimated)


def test_level_view_dish_seen_edge_on_still_carries_the_cup(tmp_path: Path) -> None:
    # an estimated depth below a noun's range is no evidence against it: the dish is 5 cm "deep"
    instances = scene(_level_view(1, "dish edge-on", "blue", (0.5, 0.0)),
                      _level_view(2, "mug", "yellow", (0.5, 0.0), 0.018),
                      _level_view(3, "ball", "red", (0.3, -0.2)), _level_view(4, "block front", "blue", (0.6, 0.25)))
    plan = plan_task(RULES, tmp_path, "pick up the cup on the dish", instances, {})
    assert {o.label: o.instance_id for o in plan.objects} == {"cup": 2, "dish": 1}


def test_level_view_containers_match(tmp_path: Path) -> None:
    others = [_level_view(k + 5, kind, "grey", SPOTS[k]) for k, kind in enumerate(["block front", "can", "ball", "bowl",
                                                                              "bottle"])]
    plan = plan_task(RULES, tmp_path, "recycle the battery",
                     scene(_level_view(1, "bin", "blue", (0.5, 0.0)),
                           _level_view(2, "battery", "green", (0.4, 0.2)), *others), {})
    assert {o.label: o.instance_id for o in plan.objects} == {"battery": 2, "recycling bin": 1}


# (a cup among level-view distractors alone is not covered: a can or ball whose top no camera saw
# costs about 1.1 as a cup, the open top being what tells them apart)
@pytest.mark.parametrize(("instruction", "noun"), [
    ("insert the pen into the holder", "holder"),
    ("recycle the battery", "recycling bin"),
])
def test_level_view_distractors_are_not_task_nouns(instruction: str, noun: str, tmp_path: Path) -> None:
    # the level-view distractors alone, depth estimated like the containers: still "not in the scene"
    kinds = ["block front", "can", "ball", "bowl", "bottle"]
    keep = {"insert the pen into the holder": [measured(1, "pen", "red", (0.4, 0.2))],
            "recycle the battery": [_level_view(1, "battery", "green", (0.4, 0.2))]}[instruction]
    instances = scene(*keep, *[_level_view(k + 5, kind, "grey", SPOTS[k]) for k, kind in enumerate(kinds)])
    with pytest.raises(ObjectNotFound) as e:
        plan_task(RULES, tmp_path, instruction, instances, {})
    assert noun in e.value.noun or e.value.noun in noun
