"""Typed views of the rules data files: ``data/objects.yaml`` (vocabulary) and ``data/grammar.yaml``."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from omnimanip_cli.artifacts.io import sha256_bytes

DATA_FILES = ("objects.yaml", "grammar.yaml")
Range = tuple[float, float]


class _Data(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ExtentRanges(_Data):
    long: Range
    short: Range
    height: Range


class NounSpec(_Data):
    name: str = ""
    synonyms: list[str] = Field(min_length=1)
    extents: ExtentRanges
    aspect: Range
    open_top: bool | None = None
    grasp_part: str | None = None
    articulation: Literal["prismatic", "hinge", "screw"] | None = None


class Vocabulary(_Data):
    version: int
    colours: dict[str, list[str]]
    substances: dict[str, list[str]]
    nouns: dict[str, NounSpec]


class StageTemplate(_Data):
    action: str
    active: str | None
    passive: str | None
    part: str | None = None


class TaskRule(_Data):
    id: str
    patterns: list[str] = Field(min_length=1)
    implied: dict[str, str] = Field(default_factory=dict)
    relations: dict[str, tuple[Literal["on"], str]] = Field(default_factory=dict)
    stages: list[StageTemplate] = Field(default_factory=list)
    by_articulation: dict[str, list[StageTemplate]] = Field(default_factory=dict)


class Grammar(_Data):
    version: int
    fillers: list[str]
    max_match_cost: float = Field(gt=0)
    tasks: list[TaskRule]
    parts: list[str]


@dataclass(frozen=True)
class Knowledge:
    vocabulary: Vocabulary
    grammar: Grammar
    sha256: str  # of the data files: enters the cache key, so an edited YAML is never answered stale

    def noun(self, name: str) -> NounSpec:
        return self.vocabulary.nouns[name]

    def colour_of(self, word: str) -> str | None:
        """The colour name segment reports for an instruction's colour word."""
        for name, words in self.vocabulary.colours.items():
            if word == name or word in words:
                return name
        return None

    def known_actions(self) -> list[str]:
        return sorted({p.split()[0] for t in self.grammar.tasks for p in t.patterns})

    def known_objects(self) -> list[str]:
        return sorted(self.vocabulary.nouns)


def _read(name: str) -> bytes:
    return resources.files("omnimanip_cli.reasoning").joinpath("data", name).read_bytes()


@lru_cache(maxsize=1)
def load_knowledge() -> Knowledge:
    raw = {name: _read(name) for name in DATA_FILES}
    try:
        vocab = Vocabulary.model_validate(yaml.safe_load(raw["objects.yaml"]))
        grammar = Grammar.model_validate(yaml.safe_load(raw["grammar.yaml"]))
    except ValidationError as e:  # a packaging bug, not user input: fail loudly
        raise RuntimeError(f"reasoning/data is invalid: {e}") from e
    for key, spec in vocab.nouns.items():
        spec.name = key
    referenced = [n for ns in vocab.substances.values() for n in ns]
    referenced += [n for t in grammar.tasks for n in t.implied.values()]
    unknown = sorted(set(referenced) - set(vocab.nouns))
    if unknown:
        raise RuntimeError(f"reasoning/data: substances or implied objects name unknown nouns {unknown}")
    return Knowledge(vocab, grammar, sha256_bytes(b"".join(raw[n] for n in DATA_FILES)))
