"""Typed views of the rules data files: ``data/objects.yaml`` (vocabulary) and ``data/grammar.yaml``."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from omnimanip_cli.artifacts.io import sha256_bytes
from omnimanip_cli.artifacts.models import Action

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
    extents: ExtentRanges | None = None  # size prior; None: any size (a word whose size does not hold)
    aspect: Range | None = None
    open_top: bool | None = None
    colours: list[str] = Field(default_factory=list, description="colour names it usually has (a soft prior)")
    grasp_part: str | None = None
    articulation: Literal["prismatic", "hinge", "screw"] | None = None
    part: bool = Field(False, description="a part an object carries (door, drawer, lid, button, handle): "
                       "may be matched to a larger instance that carries it")
    rival: bool = Field(False, description="explains instances away from other nouns (measured on the suite)")
    location: bool = Field(False, description="a place, not an object (target, goal): a marker if seen")


class Compound(_Data):
    """A compound noun that names a part of an object (``laptop lid``: the laptop, its lid)."""

    noun: str
    part: str | None = None


class Vocabulary(_Data):
    version: int
    colours: dict[str, list[str]]
    substances: dict[str, list[str]]
    compounds: dict[str, Compound] = Field(default_factory=dict)
    nouns: dict[str, NounSpec]


class StageTemplate(_Data):
    action: Action
    active: str | None
    passive: str | None
    part: str | None = None
    location: str | None = None  # $slot of a location the stage acts towards


class Rewrite(_Data):
    """A regular expression over the normalised instruction and its replacement (``re.sub`` syntax)."""

    pattern: str
    replace: str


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
    prefixes: list[str] = Field(default_factory=list, description="phrases dropped at the start (can you)")
    suffixes: list[str] = Field(default_factory=list, description="phrases dropped at the end (for me)")
    rewrites: list[Rewrite] = Field(default_factory=list)
    verbs: dict[str, list[str]] = Field(default_factory=dict, description="<class> in a pattern -> phrases")
    relations: dict[str, list[str]] = Field(default_factory=dict, description="relation -> words inside a "
                                            "noun phrase (the cup on the dish)")
    modifiers: list[str] = Field(default_factory=list, description="adjectives a noun phrase may carry and "
                                 "matching ignores (small, empty, left)")
    stop_words: list[str] = Field(default_factory=list, description="words that are never part of an unknown "
                                  "noun (verbs, prepositions): a phrase holding one is no noun phrase")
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
        """The verbs the grammar knows: every phrase of the verb classes and the leading words of patterns."""
        words = {w for phrases in self.grammar.verbs.values() for w in phrases}
        for t in self.grammar.tasks:
            for p in t.patterns:
                head = p.split()[0]
                if not head.startswith(("<", "{", "[")):
                    words.update(head.split("|"))
        return sorted(words)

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
    referenced = [n for ns in vocab.substances.values() for n in ns] + [c.noun for c in vocab.compounds.values()]
    referenced += [n for t in grammar.tasks for n in t.implied.values()]
    unknown = sorted(set(referenced) - set(vocab.nouns))
    if unknown:
        raise RuntimeError(f"reasoning/data: substances or implied objects name unknown nouns {unknown}")
    classes = {m.group(1) for t in grammar.tasks for p in t.patterns for m in re.finditer(r"<(\w+)>", p)}
    if classes - set(grammar.verbs):
        raise RuntimeError(f"reasoning/data: patterns use unknown verb classes {sorted(classes - set(grammar.verbs))}")
    owners: dict[str, list[str]] = {}
    for key, spec in vocab.nouns.items():
        for syn in spec.synonyms:
            owners.setdefault(syn, []).append(key)
    for c in vocab.compounds:
        owners.setdefault(c, []).append(f"compound {c!r}")
    clashes = {s: o for s, o in owners.items() if len(o) > 1}
    if clashes:
        raise RuntimeError(f"reasoning/data: words that name more than one noun {clashes}")
    bad = sorted({c for n in vocab.nouns.values() for c in n.colours} - set(vocab.colours))
    if bad:
        raise RuntimeError(f"reasoning/data: colour priors name unknown colours {bad}")
    return Knowledge(vocab, grammar, sha256_bytes(b"".join(raw[n] for n in DATA_FILES)))
