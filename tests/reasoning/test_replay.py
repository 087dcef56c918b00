"""Backend replay: answers from recorded records, a clear miss naming the request hash."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import ReasonerError, ReplayMiss
from omnimanip_cli.reasoning.factory import make_reasoner
from tests.reasoning.fake_endpoint import FakeChatServer, Step
from tests.reasoning.scenes import task_scenes
from tests.reasoning.test_openai_backend import GOOD

INSTRUCTION, INSTANCES, _, _ = task_scenes()["pour_tea"]


def test_replay_answers_an_openai_recording_offline(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                    tmp_path: Path) -> None:
    fake_server.script = [Step(content=GOOD)]
    recorded = plan_task(openai_config, tmp_path / "run1" / "reasoner", INSTRUCTION, INSTANCES, {})
    fixture = tmp_path / "fixture"
    shutil.copytree(tmp_path / "run1" / "reasoner", fixture)
    replay = openai_config.model_copy(update={"backend": "replay", "replay_dir": str(fixture),
                                              "base_url": "http://127.0.0.1:9/v1"})
    replayed = plan_task(replay, tmp_path / "run2" / "reasoner", INSTRUCTION, INSTANCES, {})
    assert replayed.objects == recorded.objects and replayed.stages == recorded.stages
    assert replayed.reasoner == "replay"
    assert len(fake_server.received) == 1
    assert list((tmp_path / "run2" / "reasoner").glob("*.json"))  # the replayed run has its own cache


def test_replay_miss_names_the_request_hash(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    config = ReasonerConfig(backend="replay", replay_dir=str(tmp_path / "empty"))
    with pytest.raises(ReplayMiss) as e:
        plan_task(config, tmp_path / "reasoner", INSTRUCTION, INSTANCES, {})
    assert len(e.value.key) == 64 and e.value.key in str(e.value) and "decompose" in str(e.value)
    assert e.value.exit_code == 1


def test_replay_of_rules_recordings(tmp_path: Path) -> None:
    plan = plan_task(ReasonerConfig(backend="rules"), tmp_path / "rec", INSTRUCTION, INSTANCES, {})
    config = ReasonerConfig(backend="replay", replay_dir=str(tmp_path / "rec"), replay_of="rules")
    assert plan_task(config, None, INSTRUCTION, INSTANCES, {}).stages == plan.stages  # type: ignore[arg-type]


def test_replay_needs_a_folder(tmp_path: Path) -> None:
    with pytest.raises(ReasonerError, match="replay_dir"):
        make_reasoner(ReasonerConfig(backend="replay"), tmp_path)


def test_a_different_model_misses(fake_server: FakeChatServer, openai_config: ReasonerConfig, tmp_path: Path) -> None:
    fake_server.script = [Step(content=GOOD)]
    plan_task(openai_config, tmp_path / "rec", INSTRUCTION, INSTANCES, {})
    record = json.loads(next((tmp_path / "rec").glob("*.json")).read_text())
    assert record["model"] == "fake-vlm" and record["prompt_version"] == 1
    config = openai_config.model_copy(update={"backend": "replay", "replay_dir": str(tmp_path / "rec"),
                                              "model": "other-vlm"})
    with pytest.raises(ReplayMiss):
        plan_task(config, tmp_path / "run", INSTRUCTION, INSTANCES, {})
