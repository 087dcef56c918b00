"""The perception evaluation on one real simulator capture (skipped where MuJoCo cannot render)."""

from __future__ import annotations

import pytest

from omnimanip_cli.evaluation.perception_eval import METRICS, evaluate, parse_seeds, summarise


def test_parse_seeds():
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("2,5-6") == [2, 5, 6]
    with pytest.raises(ValueError):
        parse_seeds("5-2")


def test_summary_takes_medians_and_plan_accuracy():
    records = [{"mask_iou": 0.9, "plan_correct": True}, {"mask_iou": 0.7, "plan_correct": False},
               {"mask_iou": None, "plan_correct": None, "error": "x"}]
    s = summarise(records)
    assert s["mask_iou"] == pytest.approx(0.8) and s["plan_accuracy"] == 0.5 and s["failed"] == 1


def test_one_capture_end_to_end(tmp_path):
    pytest.importorskip("mujoco")
    try:
        from omnimanip_cli.sim.tasks import task_ids
    except Exception as e:  # pragma: no cover - sim package broken or missing
        pytest.skip(f"sim unavailable: {e}")
    if "pick_cup_on_dish" not in task_ids():
        pytest.skip("pick_cup_on_dish not in the suite")
    result = evaluate(["pick_cup_on_dish"], [0], image_size=(160, 120), workdir=tmp_path)
    (rec,) = result["records"]
    assert "error" not in rec, rec.get("error")
    assert set(METRICS) <= set(rec)
    assert rec["mask_iou"] > 0.7 and rec["up_err_deg"] < 5 and rec["chamfer_cm"] < 2.0
    assert result["overall"]["captures"] == 1
