"""Versioned prompt files: ``prompts/<question>.v<N>.txt``, a system part and a user template.

The file holds the system text, a line ``=== user ===``, then the user template (``string.Template``:
``$name`` placeholders, so JSON braces in the worked examples need no escaping). The version and the
file's hash both enter the cache key: editing a prompt never reuses answers to the old one.
"""

from __future__ import annotations

import json
import string
from dataclasses import dataclass
from importlib import resources
from typing import Any

from omnimanip_cli.artifacts.io import sha256_bytes
from omnimanip_cli.reasoning.types import ReasonerRequest, answer_schema

# The prompt version each question is asked with (pinned: a new file does not change old runs).
PROMPT_VERSIONS: dict[str, int] = {
    "decompose": 1,
    "ground_points": 2,
    "caption_directions": 2,
    "propose_constraints": 1,
    "check_constraint": 1,
}
USER_SEPARATOR = "=== user ==="


@dataclass(frozen=True)
class PromptTemplate:
    question: str
    version: int
    system: str
    user: string.Template
    sha256: str


@dataclass(frozen=True)
class RenderedPrompt:
    question: str
    version: int
    sha256: str
    system: str
    user: str


def load_prompt(question: str, version: int | None = None) -> PromptTemplate:
    version = PROMPT_VERSIONS[question] if version is None else version
    name = f"{question}.v{version}.txt"
    raw = resources.files("omnimanip_cli.reasoning").joinpath("prompts", name).read_text(encoding="utf-8")
    if USER_SEPARATOR not in raw:
        raise ValueError(f"prompt {name} lacks the {USER_SEPARATOR!r} line")
    system, user = raw.split(USER_SEPARATOR, 1)
    return PromptTemplate(question, version, system.strip(), string.Template(user.strip()),
                          sha256_bytes(raw.encode()))


def _as_text(value: Any) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, list):
        return "\n".join(json.dumps(v, sort_keys=True) for v in value) or "(none)"
    return json.dumps(value, sort_keys=True)


def render_prompt(request: ReasonerRequest) -> RenderedPrompt:
    """Fill the question's template with the request's fields, the image names and the answer schema."""
    template = load_prompt(request.question)
    fields = {k: _as_text(v) for k, v in request.payload().items()}
    fields["image_names"] = ", ".join(request.images) or "(none)"
    fields["schema"] = json.dumps(answer_schema(request.question), sort_keys=True)
    try:
        user = template.user.substitute(fields)
    except KeyError as e:
        raise ValueError(f"prompt {request.question}.v{template.version} uses an unknown field {e}") from e
    return RenderedPrompt(request.question, template.version, template.sha256, template.system, user)
