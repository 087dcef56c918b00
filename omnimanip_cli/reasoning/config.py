"""Typed configuration of the reasoner (the VLM seat)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class ReasonerConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    backend: str = Field("rules", description="rules | openai | replay")
    model: str = "gpt-4o"
    base_url: str | None = Field(None, description="OpenAI-compatible endpoint; None = the package default")
    api_key_env: str = Field("OPENAI_API_KEY", description="environment variable holding the key")
    temperature: float = 0.0
    timeout_s: float = Field(60.0, gt=0)
    max_retries: int = Field(3, ge=0)
    replay_dir: str | None = Field(None, description="folder of recorded request/answer files (replay)")
    replay_of: str = Field("openai", description="backend whose recordings replay answers (its cache keys)")
    structured_output: Literal["auto", "json_schema", "text"] = Field(
        "auto", description="auto: ask for a json_schema response_format, fall back to text if refused")
    max_tokens: int = Field(1024, gt=0, description="completion token limit per call")
    backoff_s: float = Field(1.0, ge=0, description="first wait after a 429/5xx/timeout; doubles per retry")
    backoff_max_s: float = Field(30.0, ge=0, description="longest single wait between retries")
    noise: float = Field(0.0, ge=0, le=1, description="evaluation device: with this probability per answer, "
                         "corrupt the ranked points or direction scores (measures what RRC recovers); 0 = off")
    noise_seed: int = Field(0, description="seed of reasoner.noise")
