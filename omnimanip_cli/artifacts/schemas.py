"""JSON Schemas of the artifact models: generated into schemas/<name>.v1.json, checked for drift."""

from __future__ import annotations

import json
from pathlib import Path

from omnimanip_cli.artifacts.io import write_text_atomic
from omnimanip_cli.artifacts.models import ARTIFACT_MODELS, CONTRACT_VERSION


def schema_text(name: str) -> str:
    model = ARTIFACT_MODELS[name]
    schema = model.model_json_schema(by_alias=True, mode="validation")
    schema = {"$schema": "https://json-schema.org/draft/2020-12/schema",
              "$id": f"omnimanip/{name}.v{CONTRACT_VERSION}.json", **schema}
    return json.dumps(schema, indent=2, sort_keys=True) + "\n"


def schema_path(directory: Path, name: str) -> Path:
    return Path(directory) / f"{name}.v{CONTRACT_VERSION}.json"


def write_schemas(directory: Path) -> list[Path]:
    paths = []
    for name in ARTIFACT_MODELS:
        p = schema_path(directory, name)
        write_text_atomic(p, schema_text(name))
        paths.append(p)
    return paths


def check_schemas(directory: Path) -> list[str]:
    """Names of schemas missing, different from the code, or left over without a model."""
    drift = []
    for name in ARTIFACT_MODELS:
        p = schema_path(directory, name)
        if not p.is_file():
            drift.append(f"{p} is missing")
        elif p.read_text() != schema_text(name):
            drift.append(f"{p} differs from omnimanip_cli.artifacts.models")
    known = {schema_path(directory, n).name for n in ARTIFACT_MODELS}
    for p in sorted(Path(directory).glob("*.json")):
        if p.name not in known:
            drift.append(f"{p} has no model")
    return drift
