"""Backend ``openai``: any OpenAI-compatible chat-completions endpoint with images (GPT-4o, vLLM, Ollama).

Images go as base64 PNG data URLs. The answer schema is requested as structured output
(``response_format: json_schema``); an endpoint that refuses it is asked again in text mode, the
prompt already carrying the schema. An answer that fails validation gets exactly one repair request
quoting the error. 429, 5xx, timeouts and dropped connections are retried ``max_retries`` times with
capped exponential backoff; the openai client's own retries are off so the bound is ours.
"""

from __future__ import annotations

import base64
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import openai

from omnimanip_cli.artifacts.io import encode_png
from omnimanip_cli.backends import register
from omnimanip_cli.reasoning.base import BackendReply, CachedReasoner, validate_answer
from omnimanip_cli.reasoning.cache import Usage
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.errors import MalformedAnswer, ReasonerError, ReasonerTimeout
from omnimanip_cli.reasoning.jsonparse import first_json_object
from omnimanip_cli.reasoning.prompts import RenderedPrompt
from omnimanip_cli.reasoning.types import ANSWER_TYPES, ReasonerRequest, answer_schema

DEFAULT_BASE_URL = "https://api.openai.com/v1"
PLACEHOLDER_KEY = "not-needed"  # local servers (vLLM, Ollama) accept any key
REPAIR_TEMPLATE = ("Your previous answer failed validation: {error}\n"
                   "Reply again with one JSON object that fits the schema, and nothing else.")


@dataclass
class Completion:
    text: str
    model: str
    usage: Usage
    calls: int
    latency_s: float


def image_part(image: np.ndarray) -> dict[str, Any]:
    data = base64.b64encode(encode_png(image)).decode("ascii")
    return {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{data}"}}


def build_messages(prompt: RenderedPrompt, images: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    content: list[dict[str, Any]] = [{"type": "text", "text": prompt.user}]
    for name, img in images.items():
        content.append({"type": "text", "text": f"Image '{name}':"})
        content.append(image_part(img))
    return [{"role": "system", "content": prompt.system}, {"role": "user", "content": content}]


def _refuses_response_format(err: openai.BadRequestError) -> bool:
    text = str(err).lower()
    return "response_format" in text or "json_schema" in text or "structured" in text


def _error_text(err: openai.APIStatusError) -> str:
    """The server's own error message when it sent one, else the client's summary."""
    body = err.body
    if isinstance(body, dict):
        inner = body.get("error", body)
        if isinstance(inner, dict) and isinstance(inner.get("message"), str):
            return inner["message"]
        if isinstance(body.get("message"), str):
            return body["message"]
    return err.message


def _retry_after_s(err: openai.APIStatusError) -> float | None:
    try:
        value = err.response.headers.get("retry-after")
        return float(value) if value is not None else None
    except (AttributeError, ValueError):
        return None


@register("reasoner", "openai")
class OpenAIReasoner(CachedReasoner):
    name = "openai"

    def __init__(self, config: ReasonerConfig, cache_dir: Path | None, client: Any = None) -> None:
        super().__init__(config, cache_dir)
        self._client = client
        self._structured = config.structured_output != "text"

    @classmethod
    def identity(cls, config: ReasonerConfig) -> tuple[str, dict[str, Any]]:
        return config.model, {"temperature": config.temperature, "max_tokens": config.max_tokens}

    @property
    def endpoint(self) -> str:
        return self.config.base_url or DEFAULT_BASE_URL

    @property
    def client(self) -> Any:
        if self._client is None:
            key = os.environ.get(self.config.api_key_env)
            if not key:
                if self.config.base_url is None:
                    raise ReasonerError(f"reasoner.backend openai: set the environment variable "
                                        f"{self.config.api_key_env} (reasoner.api_key_env) to the API key")
                key = PLACEHOLDER_KEY
            self._client = openai.OpenAI(api_key=key, base_url=self.config.base_url,
                                         timeout=self.config.timeout_s, max_retries=0)
        return self._client

    # ------------------------------------------------------------ one completion, with retries

    def _backoff(self, attempt: int, hint: float | None) -> None:
        wait = self.config.backoff_s * (2 ** attempt)
        if hint is not None:
            wait = max(wait, hint)
        time.sleep(min(wait, self.config.backoff_max_s))

    def complete(self, messages: list[dict[str, Any]], schema_name: str | None = None,
                 schema: dict[str, Any] | None = None, max_tokens: int | None = None) -> Completion:
        """One chat completion; retries 429/5xx/timeouts; drops structured output if the endpoint refuses it."""
        cfg = self.config
        calls, started = 0, time.monotonic()
        attempt, last_problem = 0, ""
        while True:
            kwargs: dict[str, Any] = {
                "model": cfg.model, "messages": messages, "temperature": cfg.temperature,
                "max_tokens": max_tokens or cfg.max_tokens, "timeout": cfg.timeout_s,
            }
            if schema is not None and self._structured:
                kwargs["response_format"] = {"type": "json_schema", "json_schema": {
                    "name": schema_name or "answer", "schema": schema, "strict": True}}
            calls += 1
            try:
                resp = self.client.chat.completions.create(**kwargs)
                break
            except openai.BadRequestError as e:
                if "response_format" in kwargs and cfg.structured_output == "auto" and _refuses_response_format(e):
                    self._structured = False  # text mode from now on; the prompt carries the schema
                    continue
                raise ReasonerError(f"{self.endpoint} refused the request (400): {_error_text(e)}") from e
            except openai.APITimeoutError as e:
                last_problem = f"no answer within {cfg.timeout_s:g} s"
                hint = None
                cause: Exception = e
            except openai.APIConnectionError as e:
                last_problem = f"cannot connect ({e.__cause__ or e})"
                hint, cause = None, e
            except (openai.RateLimitError, openai.InternalServerError) as e:
                last_problem = f"HTTP {e.status_code}: {_error_text(e)}"
                hint, cause = _retry_after_s(e), e
            except openai.APIStatusError as e:
                raise ReasonerError(f"{self.endpoint} answered HTTP {e.status_code}: {_error_text(e)}") from e
            if attempt >= cfg.max_retries:
                err_type = ReasonerTimeout if isinstance(cause, openai.APITimeoutError) else ReasonerError
                raise err_type(f"reasoner endpoint {self.endpoint} (model {cfg.model}): {last_problem}; "
                               f"gave up after {calls} attempts (reasoner.max_retries={cfg.max_retries})") from cause
            self._backoff(attempt, hint)
            attempt += 1
        text = (resp.choices[0].message.content or "") if resp.choices else ""
        u = getattr(resp, "usage", None)
        usage = Usage(prompt_tokens=getattr(u, "prompt_tokens", 0) or 0,
                      completion_tokens=getattr(u, "completion_tokens", 0) or 0,
                      total_tokens=getattr(u, "total_tokens", 0) or 0)
        return Completion(text=text, model=getattr(resp, "model", cfg.model) or cfg.model, usage=usage,
                          calls=calls, latency_s=time.monotonic() - started)

    # ------------------------------------------------------------ a question, with one repair

    def _answer(self, request: ReasonerRequest, prompt: RenderedPrompt, key: str) -> BackendReply:
        answer_type = ANSWER_TYPES[request.question]
        schema = answer_schema(request.question)
        messages = build_messages(prompt, request.images)
        first = self.complete(messages, request.question, schema)
        try:
            answer = validate_answer(answer_type, first_json_object(first.text), request)
            return BackendReply(answer, first.usage, first.calls, first.latency_s)
        except ValueError as e:
            first_error = str(e)
        messages = messages + [{"role": "assistant", "content": first.text},
                               {"role": "user", "content": REPAIR_TEMPLATE.format(error=first_error)}]
        second = self.complete(messages, request.question, schema)
        usage, calls = first.usage + second.usage, first.calls + second.calls
        try:
            answer = validate_answer(answer_type, first_json_object(second.text), request)
        except ValueError as e:
            raise MalformedAnswer(
                f"reasoner {self.config.model} at {self.endpoint}: the {request.question} answer failed "
                f"validation, also after one repair request: {e} (first error: {first_error}; request {key})"
            ) from e
        return BackendReply(answer, usage, calls, first.latency_s + second.latency_s)

    def ping(self) -> Completion:
        """A tiny request for ``omnimanip reasoner check``."""
        return self.complete([{"role": "user", "content": "Reply with the single word: ok"}], max_tokens=5)
