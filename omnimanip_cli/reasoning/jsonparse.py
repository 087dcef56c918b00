"""Pull the answer's JSON object out of a model's reply (fenced, prefixed with prose, or bare)."""

from __future__ import annotations

import json
from typing import Any


def first_json_object(text: str) -> dict[str, Any]:
    """The first ``{...}`` in ``text`` that decodes to a JSON object; ValueError when there is none."""
    decoder = json.JSONDecoder()
    start = text.find("{")
    while start != -1:
        try:
            value, _ = decoder.raw_decode(text, start)
        except json.JSONDecodeError:
            value = None
        if isinstance(value, dict):
            return value
        start = text.find("{", start + 1)
    snippet = text.strip().replace("\n", " ")[:120]
    raise ValueError(f"the reply holds no JSON object (reply starts: {snippet!r})")
