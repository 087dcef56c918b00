"""The perception evaluation on one real simulator capture (skipped where MuJoCo cannot render)."""

from __future__ import annotations

import pytest

from omnimanip_cli.evaluation.perception_eval import OBJECT_METRICS, evaluate, expected_roles, parse_seeds, summarise


def test_parse_seeds():
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("2,5-6") == [2, 5, 6]
    with pytest.raises(ValueError):
        parse_seeds("5-2")


def _obj(**kw):
    base = {k: None for k in OBJECT_METRICS}
    base.update(upright=True, symmetry_correct=None)
    base.update(kw)
    return base


def test_summary_counts_objects_without_a_value_as_failures_beside_the_median():
    objects = [_obj(mask_iou=0.9, rot_err_deg=4.0, symmetry_correct=True),
               _obj(mask_iou=0.7, rot_err_deg=30.0, symmetry_correct=False),
               _obj(missing="mask: no instance overlaps it"),
               _obj(upright=False, mask_iou=0.5, up_err_deg=90.0)]
    captures = [{"plan_correct": True, "error": None, "seconds": 1.0},
                {"plan_correct": False, "error": "mesh: lost cup", "seconds": 2.0}]
    s = summarise(captures, objects)
    assert s["objects"] == 3 and s["mask_iou"]["median"] == pytest.approx(0.8)
    assert s["mask_iou"]["failures"] == 1 and s["mask_iou"]["n"] == 2
    # the failed object does not pass the rotation target
    assert s["rot_within_10deg"] == pytest.approx(1 / 3)
    assert s["symmetry_accuracy"] == pytest.approx(0.5) and s["symmetry_failures"] == 1
    assert s["plan_accuracy"] == pytest.approx(0.5) and s["stage_failures"] == 1
    # objects that do not stand upright are summarised apart
    assert s["not_upright"]["objects"] == 1 and s["not_upright"]["up_err_deg"]["median"] == 90.0


def test_expected_roles():
    assert expected_roles(GT) == {"teapot": "both", "cup": "passive"}


def test_one_capture_end_to_end(tmp_path):
    result = evaluate(["pick_cup_on_dish"], [0], image_size=(160, 120), workdir=tmp_path)
    (cap,) = result["captures"]
    assert cap["error"] is None and cap["plan_correct"] is True
    objects = {o["object"]: o for o in result["objects"]}
    assert set(objects) == {"cup", "dish"} and objects["cup"]["role"] == "both"
    assert objects["dish"]["role"] == "passive" and objects["dish"]["symmetry_true"] == "rotational"
    for o in objects.values():
        assert o["mask_iou"] > 0.6 and o["up_err_deg"] < 5 and o["chamfer_cm"] < 2.0, o
    assert result["depth_noise"] == "realsense" and result["seed_set"] == "tuning"
    assert result["overall"]["captures"] == 1 and result["overall"]["objects"] == 2


def test_a_lost_task_object_is_a_failure_not_a_gap(tmp_path):
    from omnimanip_cli.evaluation.perception_eval import score_objects
    from omnimanip_cli.sim.capture import capture

    run = tmp_path / "run"
    capture("pick_cup_on_dish", 0, run, image_size=(96, 72), depth_noise="none")
    records, plan = score_objects(run)  # no stage ran
    assert plan is None and len(records) == 2
    assert all(r["mask_iou"] is None and r["missing"].startswith("mask") for r in records)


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
