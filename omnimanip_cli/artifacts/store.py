"""Reading and writing typed JSON artifacts, with errors that name the file and the field."""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

from pydantic import ValidationError

from omnimanip_cli.artifacts.io import read_json, write_json_atomic
from omnimanip_cli.artifacts.models import ARTIFACT_MODELS, CONTRACT_VERSION, Artifact
from omnimanip_cli.errors import BadInputError, UnknownVersionError

A = TypeVar("A", bound=Artifact)


def _field_path(loc: tuple) -> str:
    return ".".join(str(p) for p in loc) or "<root>"


def parse_artifact(data: object, model: type[A], path: Path | None = None) -> A:
    if not isinstance(data, dict):
        raise BadInputError(path, f"expected a JSON object for omnimanip/{model.name}")
    schema = data.get("schema")
    if schema != f"omnimanip/{model.name}":
        raise BadInputError(path, f"expected schema 'omnimanip/{model.name}', found {schema!r}", field="schema")
    version = data.get("version")
    if version != CONTRACT_VERSION:
        raise UnknownVersionError(
            path, f"artifact version {version!r} is not supported (this omnimanip reads version "
            f"{CONTRACT_VERSION}); re-create it with this version or upgrade omnimanip", field="version")
    try:
        return model.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        more = f" (+{len(e.errors()) - 1} more)" if len(e.errors()) > 1 else ""
        raise BadInputError(path, f"{err['msg']}{more}", field=_field_path(err["loc"])) from e


def read_artifact(path: Path, model: type[A]) -> A:
    return parse_artifact(read_json(path), model, Path(path))


def write_artifact(path: Path, artifact: Artifact) -> None:
    write_json_atomic(path, artifact.to_json_dict())


def model_for(data: dict) -> type[Artifact] | None:
    """The model of a JSON artifact from its ``schema`` field, or None for unknown names."""
    schema = data.get("schema") if isinstance(data, dict) else None
    if not isinstance(schema, str) or not schema.startswith("omnimanip/"):
        return None
    return ARTIFACT_MODELS.get(schema.split("/", 1)[1])
