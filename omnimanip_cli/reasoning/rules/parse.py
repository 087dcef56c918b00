"""Instruction -> task rule and noun phrases, by the data of ``data/grammar.yaml`` and ``data/objects.yaml``.

The parser is small on purpose; what it knows is data. An instruction is normalised (lower case,
punctuation out, polite openings and closings and filler words dropped, the rewrites applied: "use X
to V Y" -> "V Y with X", "the X that is red" -> "red X"), then matched against the task patterns in
order. A pattern is words, ``a|b`` alternatives, ``[word]`` optional words, ``<class>`` verb phrases of
a class, and ``{slot}`` noun phrases (``{part}`` a part word, ``{location}`` a place word,
``{slot:noun_key}`` a phrase that must name that noun). A noun phrase is ``[colour|modifier]* noun``, a
compound (``laptop lid``: the laptop's lid), a substance ("tea": what holds it) or ``X on|in|... Y`` (a
relation that picks among several X). Patterns whose noun phrases all resolve win; only when none
does, a pattern with one phrase of unknown words is taken, for matching by elimination.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache

from omnimanip_cli.reasoning.errors import UnknownInstruction
from omnimanip_cli.reasoning.rules.knowledge import Knowledge, TaskRule

_TOKEN = re.compile(r"\{(\w+)(?::(\w+))?\}|<(\w+)>|\[([^\]]+)\]|(\S+)")


@dataclass(frozen=True)
class NounPhrase:
    """A phrase resolved against the vocabulary: candidate nouns (several for a substance; none for
    words the vocabulary lacks), a colour, the part a compound names, and a relation to an anchor."""

    text: str
    nouns: tuple[str, ...]
    colour: str | None = None
    part: str | None = None
    relation: tuple[str, NounPhrase] | None = None

    @property
    def known(self) -> bool:
        return bool(self.nouns)


@dataclass
class ParsedTask:
    rule: TaskRule
    slots: dict[str, NounPhrase]
    part: str | None = None
    notes: list[str] = field(default_factory=list)


def normalize(instruction: str, kb: Knowledge) -> str:
    """Lower case, words only, polite openings/closings and fillers dropped, rewrites applied."""
    g = kb.grammar
    text = " ".join(re.sub(r"[^a-z0-9\s]", " ", instruction.lower().replace("-", " ")).split())
    fillers = set(g.fillers)
    changed = True
    while changed:  # "please can you ... now" peels off in any order
        changed = False
        for p in sorted(g.prefixes, key=len, reverse=True):
            if text == p or text.startswith(p + " "):
                text, changed = text[len(p):].strip(), True
        for s in sorted(g.suffixes, key=len, reverse=True):
            if text == s or text.endswith(" " + s):
                text, changed = text[: len(text) - len(s)].strip(), True
    text = " ".join(w for w in text.split() if w not in fillers)
    for r in g.rewrites:
        text = " ".join(re.sub(r.pattern, r.replace, text).split())
    return text


@lru_cache(maxsize=4096)
def _compile(pattern: str, verbs_key: tuple[tuple[str, tuple[str, ...]], ...]) -> re.Pattern[str]:
    verbs = dict(verbs_key)
    parts: list[str] = []
    for m in _TOKEN.finditer(pattern):
        slot, constraint, verb, optional, word = m.groups()
        if slot:
            name = f"{slot}__{constraint}" if constraint else slot
            parts.append((f"(?P<{name}>.+?)", False))
        elif verb:
            phrases = sorted(verbs[verb], key=len, reverse=True)
            parts.append(("(?:" + "|".join(re.escape(p) for p in phrases) + ")", False))
        elif optional:
            parts.append(("(?:" + "|".join(re.escape(a.replace("_", " ")) for a in optional.split("|")) + ")", True))
        else:
            parts.append(("(?:" + "|".join(re.escape(a.replace("_", " ")) for a in word.split("|")) + ")", False))
    regex = ""
    for k, (piece, opt) in enumerate(parts):
        if opt:
            regex += f"(?:{' ' if k else ''}{piece})?"
        else:
            regex += (" " if k else "") + piece
    return re.compile("^" + regex + "$")


def _specificity(pattern: str) -> int:
    """Words a pattern fixes (slots and optional words aside): within a task, the more specific pattern
    is tried first ("recycle X in the bin" before "recycle X"); sorting is stable."""
    return sum(1 for m in _TOKEN.finditer(pattern) if m.group(3) or m.group(5))


def pattern_regex(pattern: str, kb: Knowledge) -> re.Pattern[str]:
    return _compile(pattern, tuple(sorted((k, tuple(v)) for k, v in kb.grammar.verbs.items())))


def _head(words: list[str], kb: Knowledge) -> tuple[int, tuple[str, ...], str | None] | None:
    """(words used, nouns, part) of the longest noun, compound or substance ending ``words``."""
    best: tuple[int, tuple[str, ...], str | None] | None = None
    for compound, spec in kb.vocabulary.compounds.items():
        n = len(compound.split())
        if words[-n:] == compound.split() and (best is None or n > best[0]):
            best = (n, (spec.noun,), spec.part)
    for noun, spec in kb.vocabulary.nouns.items():
        for syn in spec.synonyms:
            n = len(syn.split())
            if words[-n:] == syn.split() and (best is None or n > best[0]):
                best = (n, (noun,), None)
    if best is None and words and words[-1] in kb.vocabulary.substances:
        best = (1, tuple(kb.vocabulary.substances[words[-1]]), None)
    return best


def _simple_phrase(text: str, kb: Knowledge, allow_unknown: bool) -> NounPhrase | None:
    words = text.split()
    if not words:
        return None
    modifiers = set(kb.grammar.modifiers)
    head = _head(words, kb)
    if head is None:
        if not allow_unknown or any(kb.colour_of(w) for w in words[-1:]) or words[-1] in kb.grammar.parts:
            return None
        rest = [w for w in words if kb.colour_of(w) is None and w not in modifiers]
        if not rest or len(rest) > 3 or any(w in kb.grammar.stop_words for w in rest):
            return None  # a verb or preposition inside: not a noun phrase
        colours = {kb.colour_of(w) for w in words} - {None}
        return NounPhrase(text, (), colours.pop() if len(colours) == 1 else None)
    n, nouns, part = head
    colours: list[str | None] = []
    for w in words[:-n]:
        if w in modifiers:
            continue
        colours.append(kb.colour_of(w))
    if any(c is None for c in colours) or len(set(colours)) > 1:
        return None
    return NounPhrase(text, nouns, colours[0] if colours else None, part)


def parse_noun_phrase(text: str, kb: Knowledge, allow_unknown: bool = False) -> NounPhrase | None:
    """``[colour|modifier]* noun``, a compound, a substance, or ``X <relation> Y``; None when it is none.

    With ``allow_unknown``, words the vocabulary lacks make a phrase without nouns (matched by elimination).
    """
    simple = _simple_phrase(text, kb, allow_unknown=False)
    if simple is not None:
        return simple
    words = text.split()
    for relation, phrases in kb.grammar.relations.items():
        for phrase in sorted(phrases, key=len, reverse=True):
            pw = phrase.split()
            for k in range(1, len(words) - len(pw)):
                if words[k:k + len(pw)] == pw:
                    head = _simple_phrase(" ".join(words[:k]), kb, allow_unknown)
                    anchor = _simple_phrase(" ".join(words[k + len(pw):]), kb, False)
                    if head is not None and anchor is not None:
                        return NounPhrase(text, head.nouns, head.colour, head.part, (relation, anchor))
    return _simple_phrase(text, kb, allow_unknown) if allow_unknown else None


def _articulated(rule: TaskRule, slots: dict[str, NounPhrase], kb: Knowledge) -> bool:
    """Whether a rule chosen by articulation applies: its object opens that way (or is unknown)."""
    if not rule.by_articulation or "object" not in slots or not slots["object"].known:
        return True
    return kb.noun(slots["object"].nouns[0]).articulation in rule.by_articulation


def _try(rule: TaskRule, m: re.Match[str], kb: Knowledge, allow_unknown: bool
         ) -> tuple[ParsedTask | None, list[str]]:
    slots: dict[str, NounPhrase] = {}
    part: str | None = None
    unknown: list[str] = []
    for name, phrase in m.groupdict().items():
        slot, _, constraint = name.partition("__")
        if slot == "part":
            if phrase not in kb.grammar.parts:
                return None, [phrase]
            part = phrase
            continue
        np_ = parse_noun_phrase(phrase, kb, allow_unknown=allow_unknown and slot != "location")
        if np_ is None:
            return None, [phrase]
        if slot == "location" and not (np_.known and kb.noun(np_.nouns[0]).location):
            return None, []
        if slot != "location" and np_.known and kb.noun(np_.nouns[0]).location:
            return None, []  # a place is no object to grasp or fit
        if constraint and constraint.replace("_", " ") not in np_.nouns:
            return None, []
        if not np_.known:
            unknown.append(phrase)
        slots[slot] = np_
    if len(unknown) > 1:
        return None, unknown
    for slot, noun in rule.implied.items():
        slots.setdefault(slot, NounPhrase(noun, (noun,), None))
    if not _articulated(rule, slots, kb):
        return None, []
    if part is not None and "object" in slots:
        named = parse_noun_phrase(part, kb)
        if named is not None and named.nouns == slots["object"].nouns:
            part = None  # "the drawer of the cabinet": the part word names the object itself
    if part is None:
        part = next((np_.part for np_ in slots.values() if np_.part), None)
    return ParsedTask(rule, slots, part), unknown


def parse_instruction(instruction: str, kb: Knowledge) -> ParsedTask:
    """The first task pattern whose noun phrases all resolve (else one with a single unknown phrase);
    UnknownInstruction lists what is known."""
    text = normalize(instruction, kb)
    unknown_phrases: list[str] = []
    refused: list[str] = []
    for allow_unknown in (False, True):
        for rule in kb.grammar.tasks:
            for pattern in sorted(rule.patterns, key=_specificity, reverse=True):
                m = pattern_regex(pattern, kb).match(text)
                if m is None:
                    continue
                parsed, unknown = _try(rule, m, kb, allow_unknown)
                if parsed is not None:
                    return parsed
                unknown_phrases += unknown
                obj = parse_noun_phrase(m.groupdict().get("object", ""), kb) if rule.by_articulation else None
                if not unknown and obj is not None and obj.known and not _articulated(rule, {"object": obj}, kb):
                    movable = [n for n, s in kb.vocabulary.nouns.items() if s.articulation in rule.by_articulation]
                    refused.append(f"cannot {rule.id} a {obj.nouns[0]!r}: it has no articulation (objects that "
                                   f"{rule.id}: {', '.join(movable)})")
    phrases = [p for p in dict.fromkeys(unknown_phrases) if parse_noun_phrase(p, kb) is None]
    detail = (f"it names no object I know ({', '.join(repr(p) for p in phrases)})" if phrases
              else refused[0] if refused else "no task pattern matches it")
    raise UnknownInstruction(unknown_message(instruction, detail, kb))


def unknown_message(instruction: str, detail: str, kb: Knowledge) -> str:
    """The known-words message: what the rules reasoner knows, for an instruction it cannot use."""
    return (f"rules reasoner cannot parse the instruction {instruction!r}: {detail}. "
            f"Known actions: {', '.join(kb.known_actions())}. Known objects: {', '.join(kb.known_objects())}. "
            f"Colours: {', '.join(sorted(kb.vocabulary.colours))}. "
            "Edit reasoning/data/*.yaml or use reasoner.backend openai.")
