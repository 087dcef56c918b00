"""Cache keys and records, prompt files and their versions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.reasoning import prompts
from omnimanip_cli.reasoning.cache import CacheRecord, ReasonerCache, image_refs, image_sha256
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.types import (
    ANSWER_TYPES,
    AxisRef,
    CaptionDirectionsRequest,
    CheckConstraintRequest,
    DecomposeRequest,
    GridSpec,
    GroundPointsRequest,
    ProposeConstraintsRequest,
    StageRef,
    answer_schema,
)

STAGE = StageRef(index=1, action="pour", active="teapot", passive="cup")
REQUESTS = [
    DecomposeRequest(instruction="pour tea into the cup", objects=[]),
    GroundPointsRequest(instruction="pour tea into the cup", stage=STAGE, object="cup", grid=GridSpec(rows=8, cols=8),
                        views=["primary", "orthogonal"]),
    CaptionDirectionsRequest(instruction="pour tea into the cup", stage=STAGE, object="teapot",
                             axes=[AxisRef(axis_id="x", color="red"), AxisRef(axis_id="z", color="blue")]),
    ProposeConstraintsRequest(instruction="pour tea into the cup", stage=STAGE, active_points=[],
                              active_directions=[], passive_points=[], passive_directions=[], kinds=["grasp"]),
    CheckConstraintRequest(instruction="pour tea into the cup", stage=STAGE, constraint="spout over the cup"),
]


@pytest.mark.parametrize("request_", REQUESTS, ids=lambda r: r.question)
def test_every_question_has_a_prompt_that_renders(request_) -> None:  # type: ignore[no-untyped-def]
    rendered = prompts.render_prompt(request_)
    assert rendered.version == prompts.PROMPT_VERSIONS[request_.question]
    assert "pour tea into the cup" in rendered.user and '"properties"' in rendered.user
    assert "$" not in rendered.user.replace("$defs", "").replace("$ref", "")
    assert "Worked example" in rendered.system


def _strict_compatible(schema: dict) -> None:
    """OpenAI strict mode: every object forbids extra keys and requires all its properties."""
    if schema.get("type") == "object" or "properties" in schema:
        assert schema.get("additionalProperties") is False
        assert set(schema["required"]) == set(schema["properties"])
    for value in schema.values():
        if isinstance(value, dict):
            _strict_compatible(value)
        elif isinstance(value, list):
            for v in value:
                if isinstance(v, dict):
                    _strict_compatible(v)


@pytest.mark.parametrize("question", sorted(ANSWER_TYPES))
def test_answer_schemas_fit_strict_structured_output(question: str) -> None:
    _strict_compatible(answer_schema(question))


def test_prompt_version_enters_the_key(monkeypatch: pytest.MonkeyPatch) -> None:
    reasoner = make_reasoner(ReasonerConfig(backend="rules"), None)
    key_v1, _ = reasoner.request_key(REQUESTS[0])  # type: ignore[attr-defined]
    original = prompts.load_prompt

    def bumped(question: str, version: int | None = None) -> prompts.PromptTemplate:
        t = original(question, version)
        return prompts.PromptTemplate(t.question, 2, t.system, t.user, t.sha256)

    monkeypatch.setattr(prompts, "load_prompt", bumped)
    key_v2, rendered = reasoner.request_key(REQUESTS[0])  # type: ignore[attr-defined]
    assert rendered.version == 2 and key_v2 != key_v1


def test_image_hash_and_key_depend_on_pixels() -> None:
    reasoner = make_reasoner(ReasonerConfig(backend="rules"), None)
    a = np.zeros((8, 8, 3), np.uint8)
    b = a.copy()
    b[3, 3, 0] = 1
    assert image_sha256(a) != image_sha256(b) and image_sha256(a) == image_sha256(a.copy())
    ka, _ = reasoner.request_key(REQUESTS[0].model_copy(update={"images": {"m": a}}))  # type: ignore[attr-defined]
    kb, _ = reasoner.request_key(REQUESTS[0].model_copy(update={"images": {"m": b}}))  # type: ignore[attr-defined]
    assert ka != kb


def test_records_and_pngs_are_written_and_read_back(tmp_path: Path) -> None:
    cache = ReasonerCache(tmp_path)
    image = np.full((6, 5, 3), 200, np.uint8)
    record = CacheRecord(key="k" * 64, question="check_constraint", backend="rules", model="rules", params={},
                         prompt_version=1, prompt_sha256="s", system="sys", user="usr", request={},
                         images=image_refs({"render": image}), answer={"verdict": "success", "reason": "ok"})
    cache.put(record, {"render": image})
    assert cache.get("k" * 64) == record and cache.keys() == ["k" * 64]
    assert (tmp_path / record.images["render"].file).is_file()
    assert not [p for p in tmp_path.rglob("*.tmp")]
    (tmp_path / ("d" * 64 + ".json")).write_text("{ truncated")
    assert cache.get("d" * 64) is None  # a damaged record is asked again
