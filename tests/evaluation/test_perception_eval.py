"""The perception evaluation on one real simulator capture (skipped where MuJoCo cannot render)."""

from __future__ import annotations

import pytest

from omnimanip_cli.evaluation.perception_eval import METRICS, evaluate, parse_seeds, summarise


def test_parse_seeds():
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("2,5-6") == [2, 5, 6]
    with pytest.raises(ValueError):
        parse_seeds("5-2")


def test_summary_takes_medians_and_plan_accuracy_and_counts_failures_apart():
    records = [{"mask_iou": 0.9, "plan_correct": True}, {"mask_iou": 0.7, "plan_correct": False},
               {"mask_iou": None, "plan_correct": None, "error": "x"},
               {"mask_iou": 0.0, "plan_correct": False, "error": "segment: no object matches"}]
    s = summarise(records)
    assert s["mask_iou"] == pytest.approx(0.8)
    # the capture that failed before a plan was written counts as a wrong plan; the one with no verdict does not
    assert s["plan_accuracy"] == pytest.approx(1 / 3)
    assert s["failures"] == 2 and s["captures"] == 4


def test_one_capture_end_to_end(tmp_path):
    result = evaluate(["pick_cup_on_dish"], [0], image_size=(160, 120), workdir=tmp_path)
    (rec,) = result["records"]
    assert "error" not in rec, rec.get("error")
    assert set(METRICS) <= set(rec)
    assert rec["mask_iou"] > 0.7 and rec["up_err_deg"] < 5 and rec["chamfer_cm"] < 2.0
    assert result["overall"]["captures"] == 1


def _plan_run(tmp_path, stages):
    from omnimanip_cli.artifacts.models import PlanObject, PlanStage, TaskPlanArtifact
    from omnimanip_cli.artifacts.rundir import RunDir
    from omnimanip_cli.artifacts.store import write_artifact

    run = RunDir(tmp_path)
    run.stage_dir("segment").mkdir(parents=True, exist_ok=True)
    plan = TaskPlanArtifact(instruction="pour tea into the cup", reasoner="rules",
                            objects=[PlanObject(instance_id=1, label="teapot", role="both"),
                                     PlanObject(instance_id=2, label="cup", role="passive"),
                                     PlanObject(instance_id=3, label="mug", role="passive")],
                            stages=[PlanStage(index=i, action=a, active=act, passive=pas)
                                    for i, (a, act, pas) in enumerate(stages)])
    write_artifact(run.stage_dir("segment") / "task_plan.json", plan)
    return run


GT = {"expected_stages": [{"action": "grasp", "active": None, "passive": "teapot"},
                          {"action": "pour", "active": "teapot", "passive": "cup"}]}
MATCH = {1: "teapot", 2: "cup"}  # instance 3 matches no ground-truth object


def test_plan_correct_compares_objects_per_stage_in_order_not_actions(tmp_path):
    from omnimanip_cli.evaluation.perception_eval import plan_correct

    ok = _plan_run(tmp_path / "a", [("lift", None, "teapot"), ("pour", "teapot", "cup")])
    assert plan_correct(ok, GT, MATCH) is True  # other action words are fine
    swapped = _plan_run(tmp_path / "b", [("pour", "teapot", "cup"), ("lift", None, "teapot")])
    assert plan_correct(swapped, GT, MATCH) is False
    short = _plan_run(tmp_path / "c", [("lift", None, "teapot")])
    assert plan_correct(short, GT, MATCH) is False
    wrong = _plan_run(tmp_path / "d", [("lift", None, "teapot"), ("pour", "teapot", "mug")])
    assert plan_correct(wrong, GT, MATCH) is False  # an unmatched instance is never the expected object
    assert plan_correct(ok, {}, MATCH) is None  # nothing to judge against
    from omnimanip_cli.artifacts.rundir import RunDir

    assert plan_correct(RunDir(tmp_path / "no_plan"), GT, MATCH) is None
