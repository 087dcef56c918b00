"""``eval primitives``: the answer key against the task modules, the scoring of one constraint against ground
truth, failures counted in the summaries, and one real capture scored end to end."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from omnimanip_cli.artifacts.models import Constraint, MotionTerm, Primitive
from omnimanip_cli.evaluation.primitives_eval import failed_stage, score_constraint, summarise_stages
from omnimanip_cli.evaluation.primitives_truth import (
    TRUTH,
    Approach,
    Axis,
    Motion,
    Part,
    Segment,
    StageTruth,
    Stick,
)
from omnimanip_cli.geometry.transforms import pose, rot_z

GRIPPER = Primitive(object=None, p=[0.0, 0.0, 0.0], v=[0.0, 0.0, 1.0])


def _references(truth: StageTruth) -> list[tuple[str, str]]:
    refs: list[tuple[str, str]] = []
    for t in (*truth.active_points, *truth.passive_points):
        refs += [(t.object, t.part)] if isinstance(t, Part) else [(t.object, t.a), (t.object, t.b)]
    for d in (truth.active_direction, truth.passive_direction, truth.motion and truth.motion.direction):
        if isinstance(d, Axis) and d.part:
            refs.append((d.object, d.part))
        if isinstance(d, Stick):
            refs += [(d.object, e) for pair in d.ends for e in pair]
    if truth.motion is not None and truth.motion.through is not None:
        refs.append((truth.motion.through.object, truth.motion.through.part))
    return refs


def test_the_answer_key_names_every_task_its_stages_objects_and_parts():
    from omnimanip_cli.sim.tasks import get_task, task_ids

    assert set(TRUTH) == set(task_ids())
    for tid, key in TRUTH.items():
        task = get_task(tid)
        assert [t.action for t in key] == [s[0] for s in task.expected_stages], tid
        scene = task.build(np.random.default_rng(0))
        sites = {o.name: set(re.findall(rf'<site name="{re.escape(o.name)}/([^"]+)"', o.body.to_xml(0)))
                 for o in scene.objects}
        for truth, (_, active, passive) in zip(key, task.expected_stages, strict=True):
            for obj, part in _references(truth):
                assert part in sites[obj], f"{tid}: {obj} has no part {part!r}"
            assert {t.object for t in truth.active_points} <= {active}, tid
            assert {t.object for t in truth.passive_points} <= {passive}, tid


# a ground truth in the simulator's format: a cabinet turned 90 degrees (+x out of the front = world +y),
# a pen along world x, a teapot upright
T_CAB = pose(rot_z(np.pi / 2), (0.6, 0.0, 0.0))
GT = {"objects": [
    {"name": "cabinet", "T_world_object": T_CAB.tolist(),
     "parts": {"drawer/handle": {"T_world_part": pose(rot_z(np.pi / 2), (0.6, 0.1, 0.15)).tolist()},
               "hinge": {"T_world_part": T_CAB.tolist()}}},
    {"name": "pen", "T_world_object": np.eye(4).tolist(),
     "parts": {"tip": {"T_world_part": pose(np.eye(3), (0.1, 0.0, 0.0)).tolist()},
               "back": {"T_world_part": pose(np.eye(3), (-0.1, 0.0, 0.0)).tolist()}}},
]}
PULL = StageTruth("pull", passive_points=(Part("cabinet", "drawer/handle"),), passive_direction=Axis("cabinet", 0),
                  motion=Motion("line", Axis("cabinet", 0)))


def _pull(p_world, v_world, axis, travel, kind="line"):
    # the perceived pose is the identity: canonical = world
    return Constraint(id="s0-c0", stage_index=0, kind="line_motion", active=GRIPPER,
                      passive=Primitive(object="drawer", point="drawer/handle", p=list(p_world), v=list(v_world)),
                      motion=MotionTerm(type=kind, origin=list(p_world), axis=list(axis), travel=travel))


def test_a_right_pull_is_plan_correct():
    rec = score_constraint(GT, PULL, _pull((0.6, 0.11, 0.15), (0, 1, 0), (0, 1, 0), 0.1), {"drawer": np.eye(4)})
    assert rec["passive_err_cm"] == pytest.approx(1.0) and rec["passive_near"] == "drawer/handle"
    assert rec["passive_dir_err_deg"] == pytest.approx(0.0, abs=1e-6) and rec["sense_right"] is True
    assert rec["axis_err_deg"] == pytest.approx(0.0, abs=1e-6)
    assert rec["plan_correct"] is True and rec["missing"] is None


def test_a_pull_that_pushes_has_the_right_axis_but_the_wrong_sense():
    rec = score_constraint(GT, PULL, _pull((0.6, 0.1, 0.15), (0, 1, 0), (0, 1, 0), -0.1), {"drawer": np.eye(4)})
    assert rec["axis_err_deg"] == pytest.approx(0.0, abs=1e-6) and rec["sense_right"] is False
    assert rec["direction_right"] is False and rec["plan_correct"] is False


def test_a_point_off_by_more_than_the_tolerance_or_an_axis_off_by_20_degrees_is_not_correct():
    far = score_constraint(GT, PULL, _pull((0.6, 0.1, 0.19), (0, 1, 0), (0, 1, 0), 0.1), {"drawer": np.eye(4)})
    assert far["passive_err_cm"] == pytest.approx(4.0) and far["points_ok"] is False and far["plan_correct"] is False
    tilted = np.array([np.sin(np.radians(20)), np.cos(np.radians(20)), 0.0])
    off = score_constraint(GT, PULL, _pull((0.6, 0.1, 0.15), (0, 1, 0), tilted, 0.1), {"drawer": np.eye(4)})
    assert off["axis_err_deg"] == pytest.approx(20.0) and off["direction_right"] is False


def test_points_go_through_the_perceived_pose_and_a_missing_pose_is_a_failure():
    T = pose(rot_z(np.pi / 2), (0.5, 0.0, 0.0))  # canonical -> world: canonical (0.1, -0.1, 0.15) = world handle
    c = _pull((0.1, -0.1, 0.15), (1, 0, 0), (0, 1, 0), 0.1)
    assert score_constraint(GT, PULL, c, {"drawer": T})["plan_correct"] is True
    rec = score_constraint(GT, PULL, c, {})
    assert rec["passive_err_cm"] is None and rec["plan_correct"] is False and "no perceived pose" in rec["missing"]


def test_a_stick_points_from_the_chosen_lower_end_and_either_end_of_a_pen_will_do():
    truth = StageTruth("insert", (Part("pen", "tip"), Part("pen", "back")), (), Stick("pen", (("tip", "back"),
                                                                                              ("back", "tip"))))

    def insert(p, v):
        return Constraint(id="c", stage_index=1, kind="axis_alignment", passive=GRIPPER,
                          active=Primitive(object="pen", p=list(p), v=list(v)))

    assert score_constraint(GT, truth, insert((-0.1, 0, 0), (1, 0, 0)), {"pen": np.eye(4)})["plan_correct"] is True
    assert score_constraint(GT, truth, insert((0.1, 0, 0), (-1, 0, 0)), {"pen": np.eye(4)})["plan_correct"] is True
    wrong = score_constraint(GT, truth, insert((0.1, 0, 0), (1, 0, 0)), {"pen": np.eye(4)})
    assert wrong["active_dir_err_deg"] == pytest.approx(180.0) and wrong["direction_right"] is False


def test_a_grasp_approach_is_judged_loosely_and_a_segment_target_anywhere_along_it():
    truth = StageTruth("grasp", passive_points=(Segment("pen", "back", "tip", 0.25, 0.75),),
                       passive_direction=Approach("pen", (0.0, 0.0, -1.0)))

    def grasp(p, v):
        return Constraint(id="c", stage_index=0, kind="grasp", active=GRIPPER,
                          passive=Primitive(object="pen", p=list(p), v=list(v)))

    tilted = (np.sin(np.radians(45)), 0.0, -np.cos(np.radians(45)))
    ok = score_constraint(GT, truth, grasp((0.03, 0.0, 0.01), tilted), {"pen": np.eye(4)})
    assert ok["passive_err_cm"] == pytest.approx(1.0) and ok["passive_dir_err_deg"] == pytest.approx(45.0)
    assert ok["plan_correct"] is True
    end = score_constraint(GT, truth, grasp((0.1, 0.0, 0.0), (0, 0, -1)), {"pen": np.eye(4)})
    assert end["passive_err_cm"] == pytest.approx(5.0)  # the segment stops 5 cm short of the tip
    assert score_constraint(GT, truth, grasp((0, 0, 0), (1, 0, 0)), {"pen": np.eye(4)})["direction_right"] is False


def test_a_hinge_axis_counts_as_a_line_and_its_offset_is_measured():
    truth = StageTruth("push", passive_direction=Axis("cabinet", 1, part="hinge", line=True),
                       motion=Motion("hinge", Axis("cabinet", 1, -1.0, part="hinge"), Part("cabinet", "hinge")))
    y_cab = T_CAB[:3, 1]  # world -x
    c = Constraint(id="c", stage_index=0, kind="hinge_arc", active=GRIPPER,
                   passive=Primitive(object="drawer", p=[0.6, 0, 0.1], v=list(-y_cab)),
                   motion=MotionTerm(type="hinge", origin=[0.6, 0.02, 0.0], axis=list(y_cab), travel=-80.0))
    rec = score_constraint(GT, truth, c, {"drawer": np.eye(4)})
    assert rec["passive_dir_err_deg"] == pytest.approx(0.0, abs=1e-6) and rec["sense_right"] is True
    assert rec["axis_offset_cm"] == pytest.approx(2.0) and rec["plan_correct"] is True


def test_failed_stages_count_in_every_summary():
    good = score_constraint(GT, PULL, _pull((0.6, 0.11, 0.15), (0, 1, 0), (0, 1, 0), 0.1), {"drawer": np.eye(4)})
    good = {**good, "task": "open_drawer", "seed": 0, "stage": 1, "action": "pull", "kind": "articulated",
            "expects": {"active_point": False, "passive_point": True, "motion": True}, "correct_rank": 1,
            "failure": None}
    bad = failed_stage("open_drawer", 1, 1, PULL, "rrc: it penetrates the table")
    s = summarise_stages([good, bad])
    assert s["stages"] == 2 and s["failures"] == 1
    assert s["point_err_cm"]["median"] == pytest.approx(1.0) and s["point_err_cm"]["failures"] == 1
    assert s["points_within_tol"] == 0.5 and s["direction_top1"] == 0.5 and s["plan_correct"] == 0.5
    assert s["axis_within_10deg"] == 0.5 and s["sense_right"] == 0.5
    assert s["by_kind"]["articulated"]["plan_correct"] == 0.5


def test_one_capture_end_to_end_and_a_wrong_plan_is_a_failure(tmp_path):
    from omnimanip_cli.evaluation.primitives_eval import evaluate, score_run

    result = evaluate(["press_red_button"], [0], image_size=(160, 120), with_rrc=True, workdir=tmp_path)
    (cap,) = result["captures"]
    assert cap["error"] is None and cap["plan_matches"] is True and cap["primitives_s"] > 0
    (stage,) = result["stages"]
    assert stage["failure"] is None and stage["rrc_iterations"] >= 1
    assert stage["passive_err_cm"] < 3.0 and stage["axis_err_deg"] < 10.0 and stage["sense_right"] is True
    assert result["overall"]["stages"] == 1 and result["seed_set"] == "tuning"
    # the kept run is reused: nothing is captured or run again
    (run,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    stamp = (run / "sim" / "ground_truth.json").stat().st_mtime_ns
    again = evaluate(["press_red_button"], [0], image_size=(160, 120), with_rrc=True, workdir=tmp_path)
    assert (run / "sim" / "ground_truth.json").stat().st_mtime_ns == stamp
    assert again["stages"][0]["passive_err_cm"] == stage["passive_err_cm"]
    # a plan whose button is another instance (another object of the scene) fails the stage, and says so
    plan_path = run / "segment" / "task_plan.json"
    plan = json.loads(plan_path.read_text())
    (button,) = plan["objects"]
    ids = [i["id"] for i in json.loads((run / "segment" / "instances.json").read_text())["instances"]]
    button["instance_id"] = next(i for i in ids if i != button["instance_id"])
    plan_path.write_text(json.dumps(plan))
    records, matches = score_run(run, "press_red_button", 0, with_rrc=True)
    assert matches is False and records[0]["failure"].startswith("plan:") and records[0]["plan_correct"] is False
