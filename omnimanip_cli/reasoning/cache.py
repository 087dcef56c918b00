"""The reasoner cache: every request and its answer under one folder, keyed by a content hash.

Layout (also what ``replay`` reads):
    <dir>/<key>.json                 a :class:`CacheRecord` (request, prompt text, answer, usage)
    <dir>/images/<image_sha>.png     the request's images, content addressed
The key hashes what determines the answer: question, prompt version and hash, the rendered prompt
text, the image hashes, the model identity and its parameters. Never the API key.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from omnimanip_cli.artifacts.io import encode_png, sha256_bytes, sha256_json, write_bytes_atomic, write_json_atomic
from omnimanip_cli.reasoning.prompts import RenderedPrompt

RECORD_SCHEMA = "omnimanip/reasoner_record"


class ImageRef(BaseModel):
    model_config = ConfigDict(extra="forbid")
    sha256: str
    file: str = Field(description="PNG path relative to the cache folder")
    shape: list[int]


class Usage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    prompt_tokens: int = 0
    completion_tokens: int = 0
    total_tokens: int = 0

    def __add__(self, other: Usage) -> Usage:
        return Usage(prompt_tokens=self.prompt_tokens + other.prompt_tokens,
                     completion_tokens=self.completion_tokens + other.completion_tokens,
                     total_tokens=self.total_tokens + other.total_tokens)


class CacheRecord(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    schema_name: str = Field(RECORD_SCHEMA, alias="schema")
    version: int = 1
    key: str
    question: str
    backend: str
    model: str
    params: dict[str, Any]
    prompt_version: int
    prompt_sha256: str
    system: str
    user: str
    request: dict[str, Any]
    images: dict[str, ImageRef]
    answer: dict[str, Any]
    usage: Usage = Usage()
    calls: int = Field(1, description="endpoint calls spent (retries and the repair request included)")
    latency_s: float = 0.0


def image_sha256(image: np.ndarray) -> str:
    """Hash of the pixels (shape, dtype, bytes), independent of the PNG encoder."""
    a = np.ascontiguousarray(image)
    return sha256_bytes(f"{a.shape}|{a.dtype}|".encode() + a.tobytes())


def request_key(prompt: RenderedPrompt, image_hashes: dict[str, str], model: str, params: dict[str, Any]) -> str:
    return sha256_json({
        "question": prompt.question,
        "prompt_version": prompt.version,
        "prompt_sha256": prompt.sha256,
        "system": prompt.system,
        "user": prompt.user,
        "images": image_hashes,
        "model": model,
        "params": params,
    })


class ReasonerCache:
    """Read and write records under one folder; writes are atomic."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def record_path(self, key: str) -> Path:
        return self.root / f"{key}.json"

    def get(self, key: str) -> CacheRecord | None:
        path = self.record_path(key)
        if not path.is_file():
            return None
        try:
            return CacheRecord.model_validate(json.loads(path.read_text()))
        except (json.JSONDecodeError, ValidationError):
            return None  # a damaged record is asked again and overwritten

    def put(self, record: CacheRecord, images: dict[str, np.ndarray]) -> None:
        for name, ref in record.images.items():
            path = self.root / ref.file
            if not path.is_file():
                write_bytes_atomic(path, encode_png(images[name]))
        write_json_atomic(self.record_path(record.key), record.model_dump(mode="json", by_alias=True))

    def keys(self) -> list[str]:
        return sorted(p.stem for p in self.root.glob("*.json")) if self.root.is_dir() else []


def image_refs(images: dict[str, np.ndarray]) -> dict[str, ImageRef]:
    refs = {}
    for name, img in images.items():
        sha = image_sha256(img)
        refs[name] = ImageRef(sha256=sha, file=f"images/{sha}.png", shape=list(np.asarray(img).shape))
    return refs
