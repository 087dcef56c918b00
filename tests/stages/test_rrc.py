"""The rrc stage on a simulated capture: accepted constraints with outcomes, exhaustion, open loop, VLM judge."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from omnimanip_cli.artifacts.models import ConstraintsArtifact, PointsArtifact, RRCArtifact
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.reasoning.errors import MalformedAnswer
from omnimanip_cli.runner import execute_stage
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.primitives import STAGE as PRIMITIVES
from omnimanip_cli.stages.rrc import STAGE as RRC
from tests.reasoning.fake_endpoint import FakeChatServer, Step
from tests.stages.perceived_runs import copy_run


@pytest.fixture
def fake_server():  # type: ignore[no-untyped-def]
    server = FakeChatServer()
    yield server
    server.close()


@pytest.fixture
def run(cup_run, tmp_path: Path):  # type: ignore[no-untyped-def]
    r = copy_run(cup_run, tmp_path / "run")
    assert execute_stage(r, PRIMITIVES, RunConfig()).outcome == "ran"
    return r


def test_every_stage_gets_an_accepted_constraint_and_outcome(run) -> None:  # type: ignore[no-untyped-def]
    assert execute_stage(run, RRC, RunConfig()).outcome == "ran"
    art = read_artifact(run.stage_dir("rrc") / "rrc.json", RRCArtifact)
    assert [s.action for s in art.stages] == ["grasp", "lift"] and art.enabled
    for st in art.stages:
        assert not st.failed and st.accepted is not None and st.T_world_active is not None
        assert st.iterations and st.iterations[-1].verdict == "success"
        for r in st.iterations[-1].renders:
            assert (run.root / r).is_file()
    lift = art.stages[1]
    assert lift.T_world_active[2][3] > 0.12  # the cup raised well above the dish


def test_exhausted_candidates_fail_with_exit_1_and_keep_the_log(run) -> None:  # type: ignore[no-untyped-def]
    path = run.stage_dir("primitives") / "constraints.json"
    cons = read_artifact(path, ConstraintsArtifact)
    for c in cons.stages[1].candidates:  # push the cup 6 cm into the dish: every candidate penetrates
        assert c.distance is not None
        c.distance.target = -0.06
    write_artifact(path, cons)
    result = execute_stage(run, RRC, RunConfig())
    assert result.outcome == "failed" and result.exit_code == 1 and "stage 1 (lift dish)" in (result.error or "")
    art = read_artifact(run.stage_dir("rrc") / "rrc.json", RRCArtifact)
    assert art.stages[1].failed and all(it.verdict == "failure" for it in art.stages[1].iterations)
    assert "penetrates" in art.stages[1].iterations[0].reason


def test_open_loop_takes_the_top_candidate_unchecked(run) -> None:  # type: ignore[no-untyped-def]
    config = RunConfig.model_validate({"rrc": {"enabled": False}})
    RRC.run(StageContext(run=run, config=config, out=run.root / "open"))
    art = read_artifact(run.root / "open" / "rrc.json", RRCArtifact)
    top = read_artifact(run.stage_dir("primitives") / "constraints.json", ConstraintsArtifact).stages[1].candidates[0]
    assert not art.enabled and art.stages[1].iterations == [] and art.stages[1].accepted == top


def test_the_vlm_checker_sees_renders_and_the_constraint(run, fake_server: FakeChatServer,  # type: ignore[no-untyped-def]
                                                         monkeypatch) -> None:
    monkeypatch.setenv("OMNIMANIP_TEST_KEY", "sk-test")
    ok = Step(content=json.dumps({"verdict": "success", "reason": "the cup is lifted"}))
    fake_server.script = [ok, ok]
    config = RunConfig.model_validate({"rrc": {"backend": "vlm"}, "reasoner": {
        "backend": "openai", "base_url": fake_server.base_url, "api_key_env": "OMNIMANIP_TEST_KEY",
        "timeout_s": 1.0, "max_retries": 0}})
    RRC.run(StageContext(run=run, config=config, out=run.root / "vlm"))
    art = read_artifact(run.root / "vlm" / "rrc.json", RRCArtifact)
    assert art.checker == "vlm" and art.stages[1].iterations[-1].reason == "vlm: the cup is lifted"
    body = fake_server.received[-1]
    assert body["response_format"]["json_schema"]["name"] == "check_constraint"
    parts = next(m for m in body["messages"] if m["role"] == "user")["content"]
    assert sum(p["type"] == "image_url" for p in parts) == 2
    text = " ".join(p["text"] for p in parts if p["type"] == "text")
    assert "cup/bottom_center" in text and "dish/top_center" in text


def test_a_malformed_verdict_gets_one_repair_then_fails(run, fake_server: FakeChatServer,  # type: ignore[no-untyped-def]
                                                        monkeypatch) -> None:
    monkeypatch.setenv("OMNIMANIP_TEST_KEY", "sk-test")
    bad = Step(content=json.dumps({"verdict": "maybe", "reason": "?"}))
    fake_server.script = [bad, bad]
    config = RunConfig.model_validate({"rrc": {"backend": "vlm"}, "reasoner": {
        "backend": "openai", "base_url": fake_server.base_url, "api_key_env": "OMNIMANIP_TEST_KEY",
        "timeout_s": 1.0, "max_retries": 0}})
    with pytest.raises(MalformedAnswer):
        RRC.run(StageContext(run=run, config=config, out=run.root / "vlm"))
    assert len(fake_server.received) == 2


def test_a_point_of_the_wrong_kind_is_refused(run) -> None:  # type: ignore[no-untyped-def]
    path = run.stage_dir("primitives") / "constraints.json"
    cons = read_artifact(path, ConstraintsArtifact)
    top = cons.stages[1].candidates[0]
    points = {p.id: p for p in read_artifact(run.stage_dir("primitives") / "points.json", PointsArtifact).points}
    wrong = points["cup/top_center"]  # lifting the cup by its top onto the dish's top: not the lift's point
    cons.stages[1].candidates = [top.model_copy(update={"active": top.active.model_copy(
        update={"point": wrong.id, "p": wrong.p_canon})})]
    write_artifact(path, cons)
    result = execute_stage(run, RRC, RunConfig.model_validate({"rrc": {"resample_primitives": False}}))
    assert result.outcome == "failed"
    art = read_artifact(run.stage_dir("rrc") / "rrc.json", RRCArtifact)
    assert "cup/top_center is no lift active point" in art.stages[1].iterations[0].reason


def test_a_wrong_point_shared_by_every_candidate_is_resampled(run) -> None:  # type: ignore[no-untyped-def]
    path = run.stage_dir("primitives") / "constraints.json"
    cons = read_artifact(path, ConstraintsArtifact)
    top = cons.stages[1].candidates[0]
    points = {p.id: p for p in read_artifact(run.stage_dir("primitives") / "points.json", PointsArtifact).points}
    wrong = points["cup/top_center"]
    cons.stages[1].candidates = [top.model_copy(update={"active": top.active.model_copy(
        update={"point": wrong.id, "p": wrong.p_canon})})]
    write_artifact(path, cons)
    assert execute_stage(run, RRC, RunConfig()).outcome == "ran"
    st = read_artifact(run.stage_dir("rrc") / "rrc.json", RRCArtifact).stages[1]
    assert st.iterations[0].phase == "initial" and st.iterations[0].verdict == "failure"
    assert st.iterations[-1].phase == "alternatives" and st.iterations[-1].verdict == "success"
    assert st.accepted is not None and st.accepted.active.point == "cup/bottom_center"
