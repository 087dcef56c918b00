"""Backend ``rules``: offline and deterministic. Decomposition is built; the other questions are not yet."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omnimanip_cli.backends import register
from omnimanip_cli.reasoning.base import BackendReply, CachedReasoner
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.errors import NotBuiltReasonerError, UnknownInstruction
from omnimanip_cli.reasoning.prompts import RenderedPrompt
from omnimanip_cli.reasoning.rules.affordances import (
    caption_directions_by_rules,
    ground_points_by_rules,
    load_affordances,
    propose_constraints_by_rules,
)
from omnimanip_cli.reasoning.rules.knowledge import Knowledge, StageTemplate, load_knowledge
from omnimanip_cli.reasoning.rules.matching import Match, assign_slots
from omnimanip_cli.reasoning.rules.parse import NounPhrase, ParsedTask, parse_instruction
from omnimanip_cli.reasoning.types import (
    AnswerStage,
    CaptionDirectionsRequest,
    ChosenObject,
    DecomposeAnswer,
    DecomposeRequest,
    GroundPointsRequest,
    ProposeConstraintsRequest,
    ReasonerRequest,
    StageLocation,
    UnverifiedObject,
)

RULES_VERSION = 2
NOT_BUILT = {
    "check_constraint": "judging rendered images (the embedded checker is rrc.backend geometric; a VLM judges "
                        "them with rrc.backend vlm and reasoner.backend openai)",
}


def _templates(parsed: ParsedTask, kb: Knowledge) -> list[StageTemplate]:
    rule = parsed.rule
    if not rule.by_articulation:
        return rule.stages
    phrase = parsed.slots["object"]
    noun = kb.noun(phrase.nouns[0]) if phrase.known else None
    if noun is None or noun.articulation not in rule.by_articulation:
        movable = [n for n, s in kb.vocabulary.nouns.items() if s.articulation in rule.by_articulation]
        what = repr(noun.name) if noun else f"{phrase.text!r} (a word I do not know: how it opens is unknown)"
        raise UnknownInstruction(f"rules reasoner: cannot {rule.id} a {what}: it has no articulation "
                                 f"(objects that {rule.id}: {', '.join(movable)})")
    return rule.by_articulation[noun.articulation]


def _labels(parsed: ParsedTask, matches: dict[str, Match]) -> dict[str, str]:
    """slot -> a unique label: the noun, with the instruction's colour when it named one."""
    labels: dict[str, str] = {}
    for slot, m in matches.items():
        colour = parsed.slots[slot].colour
        label = f"{colour} {m.noun}" if colour else m.noun
        while label in labels.values():
            label = f"{label} {m.mark}"
        labels[slot] = label
    return labels


def _resolve(value: str | None, labels: dict[str, str]) -> str | None:
    if value is None:
        return None
    if value.startswith("$"):
        return labels.get(value[1:])  # an optional slot the instruction did not fill -> None
    return value


def _with_anchors(parsed: ParsedTask) -> tuple[dict[str, NounPhrase], dict[str, tuple[str, str]]]:
    """The slots plus one per relation inside a phrase (the dish of "the cup on the dish"), and the
    relations: the rule's own and those."""
    slots = dict(parsed.slots)
    relations: dict[str, tuple[str, str]] = dict(parsed.rule.relations)
    for slot, phrase in parsed.slots.items():
        if phrase.relation is not None and slot not in relations:
            rel, anchor = phrase.relation
            slots[f"{slot}__{rel}"] = anchor
            relations[slot] = (rel, f"{slot}__{rel}")
    return slots, relations


def decompose_by_rules(request: DecomposeRequest, kb: Knowledge) -> DecomposeAnswer:
    parsed = parse_instruction(request.instruction, kb)
    templates = _templates(parsed, kb)
    slots, relations = _with_anchors(parsed)
    matches = assign_slots(slots, request.objects, kb, relations, kb.grammar.max_match_cost)
    labels = _labels(ParsedTask(parsed.rule, slots, parsed.part), matches)
    noun_of_label = {labels[s]: m.noun for s, m in matches.items()}
    centre = {o.mark: o.center for o in request.objects}
    stages, locations = [], []
    for t in templates:
        active, passive = _resolve(t.active, labels), _resolve(t.passive, labels)
        part = t.part
        if part == "$grasp_part":
            noun = noun_of_label.get(passive) if passive else None
            part = parsed.part or (kb.noun(noun).grasp_part if noun in kb.vocabulary.nouns else None)
        if t.location is not None:
            slot = t.location.lstrip("$")
            m = matches.get(slot)
            locations.append(StageLocation(stage=len(stages), name=slots[slot].text,
                                           mark=m.mark if m else None, position=centre[m.mark] if m else None))
        stages.append(AnswerStage(action=t.action, active=active, passive=passive, part=part))
    used = {s.active for s in stages} | {s.passive for s in stages}
    objects = [ChosenObject(mark=m.mark, label=labels[s]) for s, m in matches.items() if labels[s] in used]
    unverified = [UnverifiedObject(label=labels[s], reason=m.unverified) for s, m in matches.items()
                  if m.unverified and labels[s] in used]
    found = ", ".join(f"{labels[s]}=#{m.mark} (cost {m.cost:.2f}{', unverified' if m.unverified else ''})"
                      for s, m in matches.items())
    places = "".join(f"; stage {loc.stage} goes to {loc.name!r}: "
                     + (f"marker #{loc.mark}" if loc.mark else "no marker seen") for loc in locations)
    return DecomposeAnswer(reasoning=f"rules: task {parsed.rule.id!r}; {found}{places}", objects=objects,
                           stages=stages, unverified=unverified, locations=locations)


@register("reasoner", "rules")
class RulesReasoner(CachedReasoner):
    name = "rules"

    def __init__(self, config: ReasonerConfig, cache_dir: Path | None) -> None:
        super().__init__(config, cache_dir)
        self.knowledge = load_knowledge()

    @classmethod
    def identity(cls, config: ReasonerConfig) -> tuple[str, dict[str, Any]]:
        return "rules", {"rules_version": RULES_VERSION, "data_sha256": load_knowledge().sha256,
                         "affordances_sha256": load_affordances().sha256}

    def _answer(self, request: ReasonerRequest, prompt: RenderedPrompt, key: str) -> BackendReply:
        if isinstance(request, DecomposeRequest):
            return BackendReply(decompose_by_rules(request, self.knowledge), calls=0)
        if isinstance(request, GroundPointsRequest):
            return BackendReply(ground_points_by_rules(request, load_affordances()), calls=0)
        if isinstance(request, CaptionDirectionsRequest):
            return BackendReply(caption_directions_by_rules(request, load_affordances()), calls=0)
        if isinstance(request, ProposeConstraintsRequest):
            return BackendReply(propose_constraints_by_rules(request, load_affordances()), calls=0)
        raise NotBuiltReasonerError(f"reasoner.backend rules does not answer {request.question!r} yet: "
                                    f"{NOT_BUILT[request.question]} is not built (use reasoner.backend openai "
                                    f"or replay)")
