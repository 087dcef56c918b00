"""Rules backend: the twelve task instructions, colour disambiguation, unknown instruction, missing noun."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnimanip_cli.errors import StageFailed
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import NotBuiltReasonerError, ObjectNotFound, UnknownInstruction
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.types import CheckConstraintRequest, StageRef
from tests.reasoning.scenes import distractor, instance, measured, scene, task_scenes

TASKS = task_scenes()
RULES = ReasonerConfig(backend="rules")


@pytest.mark.parametrize("task", sorted(TASKS))
def test_twelve_instructions_decompose(task: str, tmp_path: Path) -> None:
    instruction, instances, stages, objects = TASKS[task]
    plan = plan_task(RULES, tmp_path / "reasoner", instruction, instances, {})
    got = [(s.action, s.active, s.passive, s.part) for s in plan.stages]
    assert got == stages
    assert [s.index for s in plan.stages] == list(range(len(stages)))
    assert {o.label: o.instance_id for o in plan.objects} == objects
    task_ids = set(objects.values())
    assert plan.obstacles == sorted(i.id for i in instances.instances if i.id not in task_ids)
    assert plan.obstacles, "every fixture has a distractor"
    assert plan.reasoner == "rules"


def test_roles_follow_the_stages(tmp_path: Path) -> None:
    instruction, instances, _, _ = TASKS["pour_tea"]
    plan = plan_task(RULES, tmp_path, instruction, instances, {})
    roles = {o.label: o.role for o in plan.objects}
    assert roles == {"teapot": "both", "cup": "passive"}  # grasped (passive), then pours (active)


@pytest.mark.parametrize("red_id", [1, 2])
def test_red_button_chosen_by_colour(red_id: int, tmp_path: Path) -> None:
    other = 3 - red_id
    instances = scene(measured(red_id, "button", "red", (0.5, 0.1)), measured(other, "button", "blue", (0.5, -0.1)))
    plan = plan_task(RULES, tmp_path, "press the red button", instances, {})
    assert [(o.label, o.instance_id) for o in plan.objects] == [("red button", red_id)]
    assert plan.obstacles == [other]


def test_a_relation_picks_but_never_rejects(tmp_path: Path) -> None:
    # one cup beside (not on) the dish, as a noisy cloud may look: still the cup of the task
    instances = scene(measured(1, "mug", "white", (0.4, 0.2)), measured(2, "dish", "blue", (0.5, -0.1)))
    plan = plan_task(RULES, tmp_path, "pick up the cup on the dish", instances, {})
    assert {o.label: o.instance_id for o in plan.objects} == {"cup": 1, "dish": 2}


def test_colour_synonym_and_missing_colour(tmp_path: Path) -> None:
    instances = scene(measured(1, "button", "grey"), measured(2, "button", "blue", (0.5, 0.2)))
    plan = plan_task(RULES, tmp_path, "Press the gray button.", instances, {})
    assert plan.objects[0].instance_id == 1
    with pytest.raises(ObjectNotFound, match="green button"):
        plan_task(RULES, tmp_path, "press the green button", instances, {})


def test_unknown_instruction_lists_actions_and_objects(tmp_path: Path) -> None:
    _, instances, _, _ = TASKS["pour_tea"]
    with pytest.raises(UnknownInstruction) as e:
        plan_task(RULES, tmp_path, "juggle the cup", instances, {})
    msg = str(e.value)
    assert "Known actions:" in msg and "pour" in msg and "insert" in msg
    assert "Known objects:" in msg and "teapot" in msg and "recycling bin" in msg
    assert isinstance(e.value, StageFailed) and e.value.exit_code == 1


def test_unknown_object_word_is_named(tmp_path: Path) -> None:
    _, instances, _, _ = TASKS["pour_tea"]
    with pytest.raises(UnknownInstruction, match="'spatula'"):
        plan_task(RULES, tmp_path, "pour tea into the spatula", instances, {})


def test_missing_noun_says_which(tmp_path: Path) -> None:
    # the flower scene without its vase
    instances = scene(measured(3, "flower", "red", (0.5, 0.0)),
                      distractor(2, "bottle", "green", (0.4, 0.2)))
    with pytest.raises(ObjectNotFound) as e:
        plan_task(RULES, tmp_path, "insert the flower into the vase", instances, {})
    assert e.value.noun == "vase" and "'vase'" in str(e.value) and e.value.exit_code == 1


def test_cannot_open_an_object_without_articulation(tmp_path: Path) -> None:
    _, instances, _, _ = TASKS["pour_tea"]
    with pytest.raises(UnknownInstruction, match="articulation"):
        plan_task(RULES, tmp_path, "open the cup", instances, {})


def test_known_labels_win_over_descriptors(tmp_path: Path) -> None:
    # an oracle/grounded_sam segment names instances: the label decides, whatever the sizes say
    instances = scene(instance(1, (0.09, 0.09, 0.2), "blue", True, label="cup"),
                      instance(2, (0.085, 0.06, 0.08), "blue", True, label="vase"),
                      instance(3, (0.22, 0.05, 0.04), "red", False, label="flower"))
    plan = plan_task(RULES, tmp_path, "insert the flower into the vase", instances, {})
    assert {o.label: o.instance_id for o in plan.objects} == {"flower": 3, "vase": 2}


def test_rules_answers_are_cached(tmp_path: Path) -> None:
    instruction, instances, _, _ = TASKS["recycle_battery"]
    cache = tmp_path / "reasoner"
    plan_task(RULES, cache, instruction, instances, {})
    records = sorted(cache.glob("*.json"))
    assert len(records) == 1
    reasoner = make_reasoner(RULES, cache)
    from omnimanip_cli.reasoning.decompose import candidate_from_instance
    from omnimanip_cli.reasoning.types import DecomposeRequest

    reasoner.decompose(DecomposeRequest(instruction=instruction,
                                        objects=[candidate_from_instance(i) for i in instances.instances]))
    assert reasoner.stats.cache_hits == 1  # type: ignore[attr-defined]


def test_rules_do_not_judge_images_and_name_the_checker_that_does(tmp_path: Path) -> None:
    reasoner = make_reasoner(RULES, tmp_path)
    stage = StageRef(index=1, action="pour", active="teapot", passive="cup")
    with pytest.raises(NotBuiltReasonerError, match="check_constraint.*rrc.backend geometric"):
        reasoner.check_constraint(CheckConstraintRequest(instruction="pour tea into the cup", stage=stage,
                                                         constraint="spout above the cup"))
