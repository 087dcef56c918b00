"""Instruction -> task rule and noun phrases, by the word patterns of ``data/grammar.yaml``."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from omnimanip_cli.reasoning.errors import UnknownInstruction
from omnimanip_cli.reasoning.rules.knowledge import Knowledge, TaskRule

_SLOT = re.compile(r"\{(\w+)\}")


@dataclass(frozen=True)
class NounPhrase:
    """A phrase resolved against the vocabulary: candidate nouns (several for a substance) and a colour."""

    text: str
    nouns: tuple[str, ...]
    colour: str | None = None


@dataclass
class ParsedTask:
    rule: TaskRule
    slots: dict[str, NounPhrase]
    part: str | None = None
    notes: list[str] = field(default_factory=list)


def normalize(instruction: str, fillers: list[str]) -> str:
    words = re.sub(r"[^a-z0-9\s-]", " ", instruction.lower()).replace("-", " ").split()
    return " ".join(w for w in words if w not in set(fillers))


def pattern_regex(pattern: str) -> re.Pattern[str]:
    parts, pos = [], 0
    for m in _SLOT.finditer(pattern):
        parts.append(re.escape(pattern[pos:m.start()]))
        parts.append(f"(?P<{m.group(1)}>.+?)")
        pos = m.end()
    parts.append(re.escape(pattern[pos:]))
    return re.compile("^" + "".join(parts) + "$")


def parse_noun_phrase(text: str, kb: Knowledge) -> NounPhrase | None:
    """``[colour]* noun`` or ``[colour]* substance``; None when a word is not in the vocabulary."""
    words = text.split()
    best: tuple[int, str] | None = None  # (synonym length in words, noun)
    for noun, spec in kb.vocabulary.nouns.items():
        for syn in spec.synonyms:
            n = len(syn.split())
            if words[-n:] == syn.split() and (best is None or n > best[0]):
                best = (n, noun)
    if best is not None:
        nouns, head_len = (best[1],), best[0]
    elif words and words[-1] in kb.vocabulary.substances:
        nouns, head_len = tuple(kb.vocabulary.substances[words[-1]]), 1
    else:
        return None
    colours = [kb.colour_of(w) for w in words[:-head_len]]
    if any(c is None for c in colours) or len(set(colours)) > 1:
        return None
    return NounPhrase(text, nouns, colours[0] if colours else None)


def parse_instruction(instruction: str, kb: Knowledge) -> ParsedTask:
    """The first task pattern whose slots all resolve; UnknownInstruction lists what is known."""
    g = kb.grammar
    text = normalize(instruction, g.fillers)
    unknown_phrases: list[str] = []
    for rule in g.tasks:
        for pattern in rule.patterns:
            m = pattern_regex(" ".join(w for w in pattern.split() if w not in g.fillers)).match(text)
            if m is None:
                continue
            slots: dict[str, NounPhrase] = {}
            part: str | None = None
            ok = True
            for slot, phrase in m.groupdict().items():
                if slot == "part":
                    if phrase not in g.parts:
                        unknown_phrases.append(phrase)
                        ok = False
                    part = phrase
                    continue
                np_ = parse_noun_phrase(phrase, kb)
                if np_ is None:
                    unknown_phrases.append(phrase)
                    ok = False
                    continue
                slots[slot] = np_
            if not ok:
                continue
            for slot, noun in rule.implied.items():
                if slot not in slots:
                    slots[slot] = NounPhrase(noun, (noun,), None)
            return ParsedTask(rule, slots, part)
    detail = (f"it names no object I know ({', '.join(repr(p) for p in dict.fromkeys(unknown_phrases))})"
              if unknown_phrases else "no task pattern matches it")
    raise UnknownInstruction(
        f"rules reasoner cannot parse the instruction {instruction!r}: {detail}. "
        f"Known actions: {', '.join(kb.known_actions())}. Known objects: {', '.join(kb.known_objects())}. "
        f"Colours: {', '.join(sorted(kb.vocabulary.colours))}. "
        "Edit reasoning/data/*.yaml or use reasoner.backend openai."
    )
