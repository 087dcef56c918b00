"""Paraphrase suite of the rules reasoner: rewordings of the twelve suite instructions give the plan of the
original instruction on the same scene (stages, labels, instances); rewordings it cannot understand, or
that name nothing in the scene, are refused with the known-words message."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import ObjectNotFound, UnknownInstruction
from tests.reasoning.scenes import task_scenes

RULES = ReasonerConfig(backend="rules")
TASKS = task_scenes()

REWORDINGS: dict[str, list[str]] = {
    "pour_tea": [
        "Pour the tea into the cup.", "please pour some tea into the cup", "pour tea in the cup",
        "fill the cup with tea", "fill up the cup with tea", "could you pour tea into the cup?",
        "pour the tea from the teapot into the cup", "pour from the teapot into the cup",
        "pour the teapot into the cup", "fill the mug with tea", "carefully pour tea into the teacup",
        "can you fill the cup with some tea please", "pour tea into the cup for me", "serve tea into the cup",
        "now pour tea into the cup", "tip the teapot into the cup",
    ],
    "insert_flower": [
        "Insert the flower in the vase.", "put the flower into the vase", "put the flower in the vase",
        "place the flower in the vase", "stick the flower into the vase", "please insert the flower into the vase",
        "could you put the flower in the vase", "insert the rose into the vase", "put the tulip in the vase",
        "place the flower inside the vase", "pick up the flower and put it in the vase",
        "carefully insert the flower into the vase now", "slide the flower into the vase",
    ],
    "insert_pen": [
        "insert the pen in the holder", "put the pen into the holder", "put the pen in the pen holder",
        "place the pencil in the pencil holder", "stick the pen into the pen cup",
        "can you insert the pen into the holder?", "please put the pen inside the holder",
        "drop the pen into the holder", "pick up the pen and put it in the holder",
        "insert the marker into the holder", "slide the pen into the holder carefully",
        "put the pen back in the holder",
    ],
    "recycle_battery": [
        "Recycle the battery!", "please recycle the battery", "throw away the battery", "throw the battery away",
        "discard the battery", "dispose of the battery", "put the battery in the recycling bin",
        "put the battery into the bin", "drop the battery in the trash can", "throw the battery in the bin",
        "can you recycle the battery", "get rid of the battery", "toss the battery into the recycling bin",
        "place the battery in the recycle bin",
    ],
    "pick_cup_on_dish": [
        "Pick up the cup on the dish.", "pick up the cup from the dish", "pick the cup up from the dish",
        "lift the cup off the dish", "lift the cup from the dish", "take the cup off the dish",
        "grab the cup from the plate", "please pick up the mug on the saucer", "remove the cup from the dish",
        "pick up the cup that is on the dish", "take the mug off the plate", "could you lift the cup off the dish",
        "pick up the cup sitting on the dish", "raise the cup from the dish",
    ],
    "fit_lid": [
        "Fit the lid on the teapot.", "put the lid on the teapot", "put the lid onto the teapot",
        "place the lid on the teapot", "cover the teapot with the lid", "put the cover on the teapot",
        "please fit the lid onto the teapot", "set the lid on the kettle", "put the lid back on the teapot",
        "close the teapot with the lid", "could you place the lid onto the pot", "fit the cap onto the teapot",
        "pick up the lid and put it on the teapot",
    ],
    "open_drawer": [
        "Open the drawer.", "please open the drawer", "pull the drawer open", "pull out the drawer",
        "pull the drawer out", "slide the drawer out", "slide out the drawer", "open the cabinet drawer",
        "open the cabinet", "can you open the drawer", "open the drawer of the cabinet",
        "slide the drawer open", "open up the drawer", "draw the drawer out",
    ],
    "close_drawer": [
        "Close the drawer.", "please close the drawer", "shut the drawer", "push the drawer in",
        "push in the drawer", "push the drawer closed", "slide the drawer in", "slide the drawer shut",
        "close the cabinet drawer", "shut the cabinet", "could you shut the drawer", "close the drawer of the cabinet",
        "push the drawer shut",
    ],
    "hammer_button": [
        "Hammer the button.", "please hammer the button", "hit the button with the hammer",
        "strike the button with the hammer", "use the hammer to press the button", "use the hammer to hit the button",
        "press the button with the hammer", "hammer the button with the hammer", "hit the button using the mallet",
        "bang the button with the hammer", "can you hammer the button", "whack the button with the hammer",
        "take the hammer and hit the button with it", "push the button using the hammer",
    ],
    "press_red_button": [
        "Press the red button.", "please press the red button", "push the red button", "press the button that is red",
        "hit the red button", "tap the red button", "press down the red button", "push down on the red button",
        "press the crimson button", "click the red button", "can you press the red button?",
        "press the red switch", "press the button which is red", "push the red button down",
    ],
    "close_laptop": [
        "Close the lid of the laptop.", "close the laptop", "shut the laptop", "close the laptop lid",
        "shut the lid of the laptop", "fold the laptop shut", "fold down the lid of the laptop",
        "please close the laptop", "push the lid of the laptop down", "close the notebook",
        "lower the lid of the laptop", "fold the lid of the laptop down", "close the computer",
        "put the lid of the laptop down",
    ],
    "open_jar": [
        "Open the jar.", "please open the jar", "unscrew the jar", "unscrew the lid of the jar",
        "take the lid off the jar", "twist the lid off the jar", "remove the lid from the jar",
        "open the lid of the jar", "twist open the jar", "can you open the jar", "open the container",
        "take the jar lid off", "twist the jar open", "open up the jar",
    ],
}

REFUSED: list[tuple[str, str]] = [
    ("pour_tea", "juggle the cup"),  # an action it does not know
    ("pour_tea", "pour tea into the spatula"),  # a word it does not know, several instances left
    ("insert_pen", "sing to the pen"),
    ("open_drawer", "make the drawer dance"),
    ("fit_lid", "fit the lid onto the flibbertigibbet"),
    ("recycle_battery", "recycle"),
    ("press_red_button", "press"),
    ("open_jar", "open the cup"),  # known, but it does not open
    ("hammer_button", "hammer"),
    ("close_laptop", "close the teapot"),
]


def _plan(instruction: str, task: str, tmp_path: Path):
    _, instances, _, _ = TASKS[task]
    return plan_task(RULES, tmp_path, instruction, instances, {})


CASES = [(task, text) for task, texts in REWORDINGS.items() for text in texts]


def test_the_suite_has_at_least_150_rewordings_across_the_twelve_tasks() -> None:
    assert len(CASES) >= 150 and set(REWORDINGS) == set(TASKS)
    assert len({t for _, t in CASES}) == len(CASES)  # no rewording counted twice


@pytest.mark.parametrize(("task", "instruction"), CASES)
def test_a_rewording_gives_the_plan_of_the_original(task: str, instruction: str, tmp_path: Path) -> None:
    original, instances, stages, objects = TASKS[task]
    want = plan_task(RULES, tmp_path / "a", original, instances, {})
    got = plan_task(RULES, tmp_path / "b", instruction, instances, {})
    assert [(s.action, s.active, s.passive, s.part) for s in got.stages] == stages
    assert [s.model_dump() for s in got.stages] == [s.model_dump() for s in want.stages]
    assert {o.label: o.instance_id for o in got.objects} == objects
    assert got.obstacles == want.obstacles
    assert not any(o.unverified for o in got.objects)


@pytest.mark.parametrize(("task", "instruction"), REFUSED)
def test_a_rewording_it_cannot_use_is_refused_with_the_known_words(task: str, instruction: str,
                                                                   tmp_path: Path) -> None:
    with pytest.raises((UnknownInstruction, ObjectNotFound)) as e:
        _plan(instruction, task, tmp_path)
    if isinstance(e.value, UnknownInstruction):
        assert "Known actions:" in str(e.value) and "Known objects:" in str(e.value)
    assert e.value.exit_code == 1
