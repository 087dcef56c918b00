"""Fixtures of the reasoning tests: a scripted local chat endpoint and an openai config pointing at it."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from omnimanip_cli.reasoning.config import ReasonerConfig
from tests.reasoning.fake_endpoint import FakeChatServer

TEST_KEY = "sk-test-SECRET-0123456789"


@pytest.fixture
def fake_server() -> Iterator[FakeChatServer]:
    server = FakeChatServer()
    yield server
    server.close()


@pytest.fixture
def openai_config(fake_server: FakeChatServer, monkeypatch: pytest.MonkeyPatch) -> ReasonerConfig:
    monkeypatch.setenv("OMNIMANIP_TEST_KEY", TEST_KEY)
    return ReasonerConfig(backend="openai", model="fake-vlm", base_url=fake_server.base_url,
                          api_key_env="OMNIMANIP_TEST_KEY", timeout_s=0.5, max_retries=1, backoff_s=0.01,
                          backoff_max_s=0.05)
