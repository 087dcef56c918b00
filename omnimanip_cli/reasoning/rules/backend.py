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
from omnimanip_cli.reasoning.rules.parse import ParsedTask, parse_instruction
from omnimanip_cli.reasoning.types import (
    AnswerStage,
    CaptionDirectionsRequest,
    ChosenObject,
    DecomposeAnswer,
    DecomposeRequest,
    GroundPointsRequest,
    ProposeConstraintsRequest,
    ReasonerRequest,
)

RULES_VERSION = 1
NOT_BUILT = {
    "check_constraint": "judging rendered images (the embedded checker is rrc.backend geometric; a VLM judges "
                        "them with rrc.backend vlm and reasoner.backend openai)",
}


def _templates(parsed: ParsedTask, kb: Knowledge) -> list[StageTemplate]:
    rule = parsed.rule
    if not rule.by_articulation:
        return rule.stages
    noun = kb.noun(parsed.slots["object"].nouns[0])
    if noun.articulation not in rule.by_articulation:
        movable = [n for n, s in kb.vocabulary.nouns.items() if s.articulation in rule.by_articulation]
        raise UnknownInstruction(f"rules reasoner: cannot {rule.id} a {noun.name!r}: it has no articulation "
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


def decompose_by_rules(request: DecomposeRequest, kb: Knowledge) -> DecomposeAnswer:
    parsed = parse_instruction(request.instruction, kb)
    matches = assign_slots(parsed.slots, request.objects, kb, parsed.rule.relations, kb.grammar.max_match_cost)
    labels = _labels(parsed, matches)
    noun_of_label = {labels[s]: m.noun for s, m in matches.items()}
    stages = []
    for t in _templates(parsed, kb):
        active, passive = _resolve(t.active, labels), _resolve(t.passive, labels)
        part = t.part
        if part == "$grasp_part":
            part = parsed.part or (kb.noun(noun_of_label[passive]).grasp_part if passive else None)
        stages.append(AnswerStage(action=t.action, active=active, passive=passive, part=part))
    used = {s.active for s in stages} | {s.passive for s in stages}
    objects = [ChosenObject(mark=m.mark, label=labels[s]) for s, m in matches.items() if labels[s] in used]
    found = ", ".join(f"{labels[s]}=#{m.mark} (cost {m.cost:.2f})" for s, m in matches.items())
    return DecomposeAnswer(reasoning=f"rules: task {parsed.rule.id!r}; {found}", objects=objects, stages=stages)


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
