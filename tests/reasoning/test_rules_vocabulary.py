"""Rules reasoner beyond the suite: the wide vocabulary, parts matched to what carries them, matches by
elimination flagged unverified, places (a target marker) as stage locations, articulations."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import UnknownInstruction
from omnimanip_cli.reasoning.rules.knowledge import load_knowledge
from tests.reasoning.scenes import distractor, instance, scene

RULES = ReasonerConfig(backend="rules")


def _stages(plan):
    return [(s.action, s.active, s.passive, s.part) for s in plan.stages]


def test_the_vocabulary_is_wide_and_every_word_names_one_noun() -> None:
    kb = load_knowledge()  # loading checks that no synonym or compound names two nouns
    assert len(kb.vocabulary.nouns) >= 200
    for word in ["door", "window", "faucet", "tap", "handle", "knob", "lever", "dial", "peg", "hole", "ring", "nail",
                 "puck", "plate", "mug", "thermos", "stick", "hoop", "basket", "shelf", "box", "bin", "coffee machine",
                 "goal"]:
        assert any(word in n.synonyms for n in kb.vocabulary.nouns.values()), word
    assert {"cabinet drawer", "jar lid"} <= set(kb.vocabulary.compounds)
    assert "pen holder" in kb.noun("holder").synonyms and "coffee machine" in kb.vocabulary.nouns


@pytest.mark.parametrize(("instruction", "kind", "stages"), [
    ("open the door", "door", [("grasp", None, "door", "handle"), ("rotate", None, "door", "handle")]),
    ("open the window", "window", [("grasp", None, "window", "handle"), ("pull", None, "window", "handle")]),
    ("slide the window open", "window", [("grasp", None, "window", "handle"), ("pull", None, "window", "handle")]),
    ("turn the faucet on", "faucet", [("grasp", None, "faucet", "handle"), ("rotate", None, "faucet", "handle")]),
])
def test_articulated_parts_open_by_their_articulation(instruction: str, kind: str, stages, tmp_path: Path) -> None:
    sizes = {"door": (0.45, 0.3, 0.3), "window": (0.46, 0.13, 0.34), "faucet": (0.12, 0.05, 0.2)}
    instances = scene(instance(1, sizes[kind], "grey", False), distractor(2, "ball", "red", (0.3, 0.2)))
    plan = plan_task(RULES, tmp_path, instruction, instances, {})
    assert _stages(plan) == stages and plan.objects[0].instance_id == 1


def test_a_button_is_matched_to_the_box_that_carries_it(tmp_path: Path) -> None:
    # a button on top of a 24 cm box: the box is the instance; a ball is not
    instances = scene(instance(1, (0.24, 0.24, 0.31), "yellow", False), distractor(2, "ball", "red", (0.3, 0.2)))
    plan = plan_task(RULES, tmp_path, "press the button", instances, {})
    assert _stages(plan) == [("press", None, "button", "top")] and plan.objects[0].instance_id == 1


def test_push_the_mug_under_the_machine_is_one_push_with_the_mug(tmp_path: Path) -> None:
    instances = scene(instance(1, (0.25, 0.22, 0.37), "red", True, (0.0, 0.85)),
                      instance(2, (0.08, 0.05, 0.07), "white", True, (-0.09, 0.6)))
    plan = plan_task(RULES, tmp_path, "push the mug under the coffee machine", instances, {})
    assert _stages(plan) == [("push", "cup", "coffee machine", None)]
    assert {o.label: o.instance_id for o in plan.objects} == {"cup": 2, "coffee machine": 1}


def _puck_scene(with_marker: bool):
    puck = instance(1, (0.04, 0.04, 0.04), "red", False, (-0.1, 0.65))
    marker = instance(2, (0.04, 0.03, 0.097), "blue", False, (0.07, 0.87))
    marker.flagged = "floats 0.066 m above the plane with the space below it seen through: a held or hanging object"
    return scene(puck, marker) if with_marker else scene(puck, distractor(3, "bowl", "green", (0.3, 0.3)))


def test_a_target_is_a_place_with_the_markers_position(tmp_path: Path) -> None:
    plan = plan_task(RULES, tmp_path, "put the puck on the target", _puck_scene(True), {})
    assert _stages(plan) == [("grasp", None, "puck", None), ("place", "puck", None, None)]
    loc = plan.stages[1].location
    assert loc is not None and loc.name == "target" and loc.instance_id == 2
    assert loc.position == pytest.approx([0.07, 0.87, 0.0485])
    assert [o.label for o in plan.objects] == ["puck"] and 2 not in plan.obstacles
    assert plan.stages[0].location is None


def test_a_target_without_a_marker_is_a_place_without_a_position(tmp_path: Path) -> None:
    plan = plan_task(RULES, tmp_path, "put the puck on the goal", _puck_scene(False), {})
    loc = plan.stages[1].location
    assert loc is not None and loc.name == "goal" and loc.position is None and loc.instance_id is None
    assert plan.obstacles == [3]


def test_an_unknown_noun_is_matched_by_elimination_and_flagged(tmp_path: Path) -> None:
    instances = scene(instance(1, (0.15, 0.014, 0.014), "dark", False), instance(2, (0.2, 0.2, 0.3), "teal", True))
    plan = plan_task(RULES, tmp_path, "insert the pen into the gizmo", instances, {})
    assert _stages(plan) == [("grasp", None, "pen", None), ("insert", "pen", "gizmo", None)]
    by_label = {o.label: o for o in plan.objects}
    assert by_label["gizmo"].instance_id == 2 and "elimination" in (by_label["gizmo"].unverified or "")
    assert by_label["pen"].unverified is None


def test_an_unknown_noun_with_several_candidates_left_is_refused(tmp_path: Path) -> None:
    instances = scene(instance(1, (0.15, 0.014, 0.014), "dark", False), distractor(2, "bowl", "green", (0.3, 0.3)),
                      distractor(3, "can", "red", (0.6, -0.2)))
    with pytest.raises(UnknownInstruction) as e:
        plan_task(RULES, tmp_path, "insert the pen into the gizmo", instances, {})
    msg = str(e.value)
    assert "'gizmo'" in msg and "2 instances are left" in msg and "Known objects:" in msg and "#3" in msg
