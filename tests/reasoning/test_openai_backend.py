"""Backend openai against a scripted local endpoint: images, structured output, retries, timeout, repair, cache."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import candidate_from_instance
from omnimanip_cli.reasoning.errors import MalformedAnswer, ReasonerError, ReasonerTimeout
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.types import DecomposeRequest
from tests.reasoning.conftest import TEST_KEY
from tests.reasoning.fake_endpoint import FakeChatServer, Step
from tests.reasoning.scenes import task_scenes

INSTRUCTION, INSTANCES, _, _ = task_scenes()["pour_tea"]
GOOD = json.dumps({
    "reasoning": "grasp the teapot, pour into the cup",
    "objects": [{"mark": 2, "label": "teapot"}, {"mark": 3, "label": "cup"}],
    "stages": [{"action": "grasp", "active": None, "passive": "teapot", "part": "handle"},
               {"action": "pour", "active": "teapot", "passive": "cup", "part": None}],
})


def _request(seed: int = 0) -> DecomposeRequest:
    rng = np.random.default_rng(seed)
    image = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
    return DecomposeRequest(instruction=INSTRUCTION, objects=[candidate_from_instance(i) for i in INSTANCES.instances],
                            images={"marked_front": image})


def _user_parts(body: dict) -> list[dict]:
    return next(m for m in body["messages"] if m["role"] == "user")["content"]


def test_images_instruction_and_schema_reach_the_endpoint(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                          tmp_path: Path) -> None:
    fake_server.script = [Step(content=GOOD)]
    answer = make_reasoner(openai_config, tmp_path).decompose(_request())
    assert [s.action for s in answer.stages] == ["grasp", "pour"]
    (body,) = fake_server.received
    assert body["model"] == "fake-vlm" and body["temperature"] == 0.0
    parts = _user_parts(body)
    texts = " ".join(p["text"] for p in parts if p["type"] == "text")
    assert INSTRUCTION in texts and "marked_front" in texts
    images = [p for p in parts if p["type"] == "image_url"]
    assert len(images) == 1 and images[0]["image_url"]["url"].startswith("data:image/png;base64,")
    fmt = body["response_format"]
    assert fmt["type"] == "json_schema" and fmt["json_schema"]["name"] == "decompose"
    assert set(fmt["json_schema"]["schema"]["required"]) == {"reasoning", "objects", "stages"}
    assert fake_server.headers[0]["authorization"] == f"Bearer {TEST_KEY}"


def test_500_then_good_answer_succeeds_after_a_retry(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                     tmp_path: Path) -> None:
    fake_server.script = [Step(status=500, error="overloaded"), Step(content=GOOD)]
    reasoner = make_reasoner(openai_config, tmp_path)
    answer = reasoner.decompose(_request())
    assert answer.objects[0].label == "teapot"
    assert len(fake_server.received) == 2
    record = json.loads(next(tmp_path.glob("*.json")).read_text())
    assert record["calls"] == 2 and record["usage"]["total_tokens"] == 150


def test_429_is_retried_and_retries_are_bounded(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                tmp_path: Path) -> None:
    fake_server.script = [Step(status=429), Step(status=503), Step(status=500)]
    with pytest.raises(ReasonerError, match="HTTP 503: scripted error; gave up after 2 attempts"):
        make_reasoner(openai_config, tmp_path).decompose(_request())
    assert len(fake_server.received) == 2  # max_retries=1


def test_hung_server_hits_the_timeout(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                      tmp_path: Path) -> None:
    fake_server.script = [Step(hang_s=5.0), Step(hang_s=5.0)]
    started = time.monotonic()
    with pytest.raises(ReasonerTimeout, match=r"no answer within 0.5 s; gave up after 2 attempts"):
        make_reasoner(openai_config, tmp_path).decompose(_request())
    assert time.monotonic() - started < 3.0
    assert not list(tmp_path.glob("*.json"))  # nothing cached for a failed request


def test_malformed_answer_gets_exactly_one_repair_then_fails(fake_server: FakeChatServer,
                                                             openai_config: ReasonerConfig, tmp_path: Path) -> None:
    fake_server.script = [Step(content="Sure! The teapot."), Step(content='{"objects": []}')]
    with pytest.raises(MalformedAnswer) as e:
        make_reasoner(openai_config, tmp_path).decompose(_request())
    assert len(fake_server.received) == 2
    repair = fake_server.received[1]["messages"]
    assert repair[-2] == {"role": "assistant", "content": "Sure! The teapot."}
    assert "failed validation" in repair[-1]["content"] and "no JSON object" in repair[-1]["content"]
    assert "also after one repair request" in str(e.value) and e.value.exit_code == 1


def test_repair_fixes_an_answer_naming_an_unknown_mark(fake_server: FakeChatServer,
                                                       openai_config: ReasonerConfig, tmp_path: Path) -> None:
    bad = json.loads(GOOD)
    bad["objects"][0]["mark"] = 9
    fake_server.script = [Step(content="```json\n" + json.dumps(bad) + "\n```"), Step(content=GOOD)]
    answer = make_reasoner(openai_config, tmp_path).decompose(_request())
    assert answer.objects[0].mark == 2
    assert "mark 9 is not in the image" in fake_server.received[1]["messages"][-1]["content"]


def test_text_mode_fallback_when_structured_output_is_refused(fake_server: FakeChatServer,
                                                              openai_config: ReasonerConfig, tmp_path: Path) -> None:
    fake_server.script = [Step(status=400, error="response_format json_schema is not supported"),
                          Step(content="Here you go: " + GOOD + " Hope it helps.")]
    answer = make_reasoner(openai_config, tmp_path).decompose(_request())
    assert len(answer.stages) == 2
    assert "response_format" in fake_server.received[0] and "response_format" not in fake_server.received[1]
    assert '"required"' in _user_parts(fake_server.received[1])[0]["text"]  # the prompt carries the schema


def test_cache_stops_a_second_identical_call(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                             tmp_path: Path) -> None:
    fake_server.script = [Step(content=GOOD), Step(content=GOOD)]
    first = make_reasoner(openai_config, tmp_path).decompose(_request())
    again = make_reasoner(openai_config, tmp_path)
    second = again.decompose(_request())
    assert first == second and len(fake_server.received) == 1
    assert again.stats.cache_hits == 1  # type: ignore[attr-defined]
    make_reasoner(openai_config, tmp_path).decompose(_request(seed=1))  # another image: asked
    assert len(fake_server.received) == 2
    assert len(list(tmp_path.glob("*.json"))) == 2 and len(list((tmp_path / "images").glob("*.png"))) == 2


def test_api_key_is_in_no_cache_file(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                     tmp_path: Path) -> None:
    fake_server.script = [Step(status=500), Step(content="no json"), Step(content=GOOD)]
    make_reasoner(openai_config, tmp_path).decompose(_request())
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert files
    for path in files:
        assert TEST_KEY.encode() not in path.read_bytes(), path


def test_missing_key_for_the_public_endpoint_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                                              tmp_path: Path) -> None:
    monkeypatch.delenv("OMNIMANIP_NO_SUCH_KEY", raising=False)
    config = ReasonerConfig(backend="openai", api_key_env="OMNIMANIP_NO_SUCH_KEY")
    with pytest.raises(ReasonerError, match="OMNIMANIP_NO_SUCH_KEY"):
        make_reasoner(config, tmp_path).decompose(_request())


def test_refused_request_is_not_retried(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                        tmp_path: Path) -> None:
    fake_server.script = [Step(status=401, error="bad key")]
    with pytest.raises(ReasonerError, match="HTTP 401: bad key"):
        make_reasoner(openai_config, tmp_path).decompose(_request())
    assert len(fake_server.received) == 1
