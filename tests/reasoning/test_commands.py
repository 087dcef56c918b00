"""``omnimanip reasoner check`` through typer's CliRunner on reasoner_app."""

from __future__ import annotations

from pathlib import Path

import yaml
from typer.testing import CliRunner

from omnimanip_cli.reasoning.commands import reasoner_app
from omnimanip_cli.reasoning.config import ReasonerConfig
from tests.reasoning.fake_endpoint import FakeChatServer, Step

runner = CliRunner()


def _write_config(path: Path, config: ReasonerConfig) -> Path:
    path.write_text(yaml.safe_dump({"reasoner": config.model_dump(mode="json")}))
    return path


def test_check_reports_model_latency_and_tokens(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                tmp_path: Path) -> None:
    fake_server.script = [Step(content="ok")]
    result = runner.invoke(reasoner_app, ["check", "--config", str(_write_config(tmp_path / "c.yaml", openai_config))])
    assert result.exit_code == 0, result.output
    assert "model: fake-vlm" in result.output and "latency:" in result.output
    assert "tokens: prompt 120, completion 30, total 150" in result.output
    (body,) = fake_server.received
    assert body["max_tokens"] == 5 and "response_format" not in body


def test_check_fails_with_exit_1_on_a_dead_endpoint(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                                    tmp_path: Path) -> None:
    fake_server.script = [Step(status=500), Step(status=500)]
    result = runner.invoke(reasoner_app, ["check", "--config", str(_write_config(tmp_path / "c.yaml", openai_config))])
    assert result.exit_code == 1 and "gave up after 2 attempts" in result.output


def test_check_on_the_rules_backend_is_offline(tmp_path: Path) -> None:
    result = runner.invoke(reasoner_app, ["check", "--set", "reasoner.backend=rules"])
    assert result.exit_code == 0 and "offline" in result.output


def test_check_bad_config_exits_2(tmp_path: Path) -> None:
    result = runner.invoke(reasoner_app, ["check", "--set", "reasoner.timeout_s=-1"])
    assert result.exit_code == 2 and "timeout_s" in result.output
