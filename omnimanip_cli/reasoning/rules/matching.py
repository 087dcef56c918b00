"""Match the instruction's nouns to segment's instances: a descriptor cost, then Hungarian assignment.

Cost of a noun for an instance (0 = fits everything the vocabulary expects):
- per extent (long, short, height) and for the aspect ratio: log-ratio outside the expected range,
  in units of a factor 1.2 (a cup 1.2x taller than the tallest cup expected costs 1), plus up to
  TYPICAL_COST inside it, growing from the range's (geometric) centre: breaks ties between nouns
  whose ranges overlap (a can also fits the jar's range, but at its edge). A short extent below its
  range counts SHORT_UNDER_WEIGHT as much: one view truncates an object's depth, never inflates it;
  and nothing when segment did not observe it at all but bounded it by free space
  (``depth_estimated``: a level view of one side; a dish seen edge-on behind a cup is 5 cm deep);
- a cavity seen where the noun has none: OPEN_TOP_COST; no cavity seen where the noun has one:
  OPEN_MISSED_COST (as strong: it is what tells a cup from a can); an open top segment could not
  observe (None: no camera looked into the top) is no evidence either way; a named colour not matching: COLOUR_COST;
- explained away: when another noun of the vocabulary fits the instance better by more than
  RIVAL_GAP, the excess counts again (a block is a block before it is a small, closed cup). The
  vocabulary names the suite's distractors (block, can, ball, bottle, bowl) for this;
- a label segment already knows (oracle, grounded_sam): 0 if it names the noun, LABEL_COST if not;
- a relation (``on``): RELATION_COST when the instance does not stand on its anchor.
Nouns without relations are assigned first (scipy's linear_sum_assignment), then the related ones.
The "not in the scene" limit applies to the descriptor cost alone: a relation picks among candidates
(which cup is on the dish) but never rejects the only one (a noisy cloud may not look "on").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from omnimanip_cli.reasoning.errors import ObjectNotFound, UnknownInstruction
from omnimanip_cli.reasoning.rules.knowledge import Knowledge, NounSpec
from omnimanip_cli.reasoning.rules.parse import NounPhrase
from omnimanip_cli.reasoning.types import ObjectCandidate

RANGE_UNIT = math.log(1.2)  # ranges cover what segment measures over the suite's seeds: step out firmly
TYPICAL_COST = 0.25
OPEN_TOP_COST = 1.5  # a cavity seen on a noun expected closed: the strongest shape cue
OPEN_MISSED_COST = 1.5  # no cavity seen on a noun expected open: as strong (what tells a cup from a can)
SHORT_UNDER_WEIGHT = 0.35  # a single view truncates depth: a short extent below range is weak evidence
RIVAL_GAP = 0.5  # at 45 deg the true noun trails the best other noun by at most 0.3 (tuning seeds)
COLOUR_COST = 4.0
COLOUR_PRIOR_COST = 0.5  # a noun's usual colours (a banana is yellow) are a soft prior, not a rule
LABEL_COST = 2.0
FLAGGED_COST = 0.5
RELATION_COST = 3.0
NO_PRIOR_COST = 0.5  # a noun without a size prior fits any instance, worse than one whose prior holds
CARRIER_COST = 1.0  # a part (door, button, lid) matched to the larger instance that carries it
CARRIER_REACH = 1.5
MARKER_HEIGHT = 0.015  # m: a marker lying on the table is flat


@dataclass(frozen=True)
class Match:
    slot: str
    noun: str
    mark: int
    cost: float
    unverified: str | None = None  # why the match is not checked against the vocabulary (elimination)


def _outside(value: float, lo: float, hi: float, under_weight: float = 1.0) -> float:
    value = max(value, 1e-4)
    outside = max(0.0, under_weight * math.log(lo / value), math.log(value / hi)) / RANGE_UNIT
    half_width = max(0.5 * math.log(hi / lo), 1e-6)
    off_centre = min(1.0, abs(math.log(value / math.sqrt(lo * hi))) / half_width)
    return outside + TYPICAL_COST * off_centre


def shape_cost(spec: NounSpec, c: ObjectCandidate) -> float:
    """How well the instance's extents, aspect and open top fit the noun (colour and label aside)."""
    e = spec.extents
    under = 0.0 if c.depth_estimated else SHORT_UNDER_WEIGHT  # an estimated depth is no evidence below range
    cost = NO_PRIOR_COST if e is None else (_outside(c.extents[0], *e.long) + _outside(c.extents[1], *e.short, under)
                                            + _outside(c.extents[2], *e.height))
    if spec.aspect is not None:
        cost += _outside(c.aspect, *spec.aspect)
    if spec.open_top is not None and c.open_top is not None and spec.open_top != c.open_top:
        cost += OPEN_TOP_COST if c.open_top else OPEN_MISSED_COST
    return cost


def rival(spec: NounSpec, c: ObjectCandidate, kb: Knowledge, exclude: tuple[str, ...] = ()) -> tuple[float, str]:
    """The explained-away excess of ``spec`` on ``c`` and the noun that explains ``c`` best instead."""
    own = shape_cost(spec, c)
    others = [(shape_cost(s, c), n) for n, s in kb.vocabulary.nouns.items()
              if s.rival and n != spec.name and n not in exclude]
    if not others:
        return 0.0, ""
    best, noun = min(others)
    return max(0.0, own - best - RIVAL_GAP), noun


def descriptor_cost(spec: NounSpec, colour: str | None, c: ObjectCandidate, kb: Knowledge,
                    exclude: tuple[str, ...] = (), carrier: bool = True) -> float:
    """Shape cost plus the explained-away excess, colour and flag; a known label decides alone.
    ``exclude``: nouns that are no rivals (the other nouns a substance names)."""
    if c.label:
        known = c.label.lower().strip()
        return 0.0 if known == spec.name or known in spec.synonyms else LABEL_COST
    cost = shape_cost(spec, c) + rival(spec, c, kb, exclude)[0]
    if carrier and spec.part and cost > CARRIER_COST and carries(spec, c) and not _explained(spec, c, kb):
        cost = CARRIER_COST
    seen = kb.colour_of(c.color_name.lower())
    if colour is not None and seen != colour:
        cost += COLOUR_COST
    elif colour is None and spec.colours and seen not in spec.colours:
        cost += COLOUR_PRIOR_COST
    if c.flagged:
        cost += FLAGGED_COST
    return cost


def carries(part: NounSpec, c: ObjectCandidate) -> bool:
    """Whether an instance is large enough to carry the part (a cabinet its drawer, a box its button):
    clearly longer than the part can be (CARRIER_REACH times its longest), and at least its smallest
    size along the other extents (the short one may be the part's thickness)."""
    if part.extents is None:
        return True
    e = part.extents
    return (c.extents[0] >= CARRIER_REACH * e.long[1] and c.extents[1] >= 0.5 * e.short[0]
            and c.extents[2] >= e.height[0])


def _explained(spec: NounSpec, c: ObjectCandidate, kb: Knowledge) -> bool:
    """Whether another measured noun, one without this part, fits the instance better than a carrier would
    (a laptop is no button's box; it does carry a lid)."""
    return any(s.rival and n != spec.name and s.grasp_part != spec.name
               and shape_cost(s, c) <= CARRIER_COST for n, s in kb.vocabulary.nouns.items())


def related(c: ObjectCandidate, anchor: ObjectCandidate, relation: str) -> bool:
    """Whether an instance stands in ``relation`` (on, in, under, near) to the anchor instance."""
    if relation in ("on", "in"):
        return stands_on(c, anchor) or _inside(c, anchor)
    if relation == "under":
        return c.center[2] < anchor.center[2] and _horizontal(c, anchor) <= 0.6 * _reach(anchor)
    return _horizontal(c, anchor) <= max(0.3, _reach(anchor))  # near, beside, next to


def _horizontal(a: ObjectCandidate, b: ObjectCandidate) -> float:
    return float(np.hypot(a.center[0] - b.center[0], a.center[1] - b.center[1]))


def _reach(c: ObjectCandidate) -> float:
    return max(c.bbox_max[0] - c.bbox_min[0], c.bbox_max[1] - c.bbox_min[1])


def _inside(c: ObjectCandidate, box: ObjectCandidate) -> bool:
    return all(box.bbox_min[k] - 0.01 <= c.center[k] <= box.bbox_max[k] + 0.01 for k in range(3))


def stands_on(c: ObjectCandidate, support: ObjectCandidate) -> bool:
    """Centre above the support's footprint and bottom near or above the support's top."""
    horizontal = float(np.hypot(c.center[0] - support.center[0], c.center[1] - support.center[1]))
    footprint = 0.6 * max(support.bbox_max[0] - support.bbox_min[0], support.bbox_max[1] - support.bbox_min[1])
    return horizontal <= footprint and c.bbox_min[2] >= support.bbox_max[2] - 0.02 and c.center[2] > support.center[2]


def _phrase_cost(phrase: NounPhrase, c: ObjectCandidate, kb: Knowledge, carrier: bool = True) -> tuple[float, str]:
    """Lowest cost over the phrase's candidate nouns (a substance names several) and the noun chosen."""
    return min((descriptor_cost(kb.noun(n), phrase.colour, c, kb, phrase.nouns, carrier), n) for n in phrase.nouns)


def _describe(c: ObjectCandidate) -> str:
    ext = "x".join(f"{v * 100:.0f}" for v in c.extents)
    top = {True: ", open top", False: "", None: ", top not seen"}[c.open_top]
    return f"#{c.mark} ({c.color_name}, {ext} cm{top})"


def _looks_like(phrase: NounPhrase, c: ObjectCandidate, kb: Knowledge) -> str:
    if c.label:
        return ""
    excess, noun = min(rival(kb.noun(n), c, kb, phrase.nouns) for n in phrase.nouns)
    return f", which looks more like a {noun}" if excess > 0 else ""


def _candidate(candidates: list[ObjectCandidate], mark: int) -> ObjectCandidate:
    return next(x for x in candidates if x.mark == mark)


def floats(c: ObjectCandidate) -> bool:
    """Segment flagged the instance as floating above the plane (a marker, a held or hanging object)."""
    return bool(c.flagged) and c.flagged.startswith("floats")


def assign_slots(slots: dict[str, NounPhrase], candidates: list[ObjectCandidate], kb: Knowledge,
                 relations: dict[str, tuple[str, str]], max_cost: float) -> dict[str, Match]:
    """One instance per slot, minimising the summed cost; ObjectNotFound names the noun without a match.

    Known nouns first (those without a relation, then the related ones), then a phrase of unknown
    words by elimination (the one instance left, flagged unverified), then places (a marker when one
    fits; no match otherwise)."""
    places = [sl for sl, p in slots.items() if p.known and kb.noun(p.nouns[0]).location]
    unknown = [sl for sl, p in slots.items() if not p.known]
    known = [sl for sl in slots if sl not in places and sl not in unknown]
    related_slots = [sl for sl in known if sl in relations and relations[sl][1] in slots]
    matches: dict[str, Match] = {}
    for group in ([sl for sl in known if sl not in related_slots], related_slots):
        if group:
            matches.update(_assign(group, slots, candidates, kb, relations, matches, max_cost))
    for slot in unknown:
        matches[slot] = _eliminate(slot, slots[slot], candidates, kb, matches)
    for slot in places:
        m = _place(slot, slots[slot], candidates, kb, matches, max_cost)
        if m is not None:
            matches[slot] = m
    return matches


def _assign(group: list[str], slots: dict[str, NounPhrase], candidates: list[ObjectCandidate], kb: Knowledge,
            relations: dict[str, tuple[str, str]], matches: dict[str, Match], max_cost: float) -> dict[str, Match]:
    free = [c for c in candidates if c.mark not in {m.mark for m in matches.values()}]
    cost = np.full((len(group), max(len(free), 1)), np.inf)  # descriptor cost: the limit
    total = cost.copy()  # plus relations: what the assignment minimises
    nouns: dict[tuple[int, int], str] = {}
    for i, slot in enumerate(group):
        # a part is matched to the instance carrying it only when no instance shows the part itself
        itself = any(_phrase_cost(slots[slot], c, kb, carrier=False)[0] <= max_cost for c in free)
        for j, c in enumerate(free):
            value, noun = _phrase_cost(slots[slot], c, kb, carrier=not itself)
            relation = 0.0
            if slot in relations and relations[slot][1] in matches:
                rel, anchor_slot = relations[slot]
                support = _candidate(candidates, matches[anchor_slot].mark)
                relation = 0.0 if related(c, support, rel) else RELATION_COST
            cost[i, j], total[i, j], nouns[(i, j)] = value, value + relation, noun
    finite = np.where(np.isfinite(total), total, 1e9)
    rows, cols = linear_sum_assignment(finite) if free else (np.array([], int), np.array([], int))
    assigned = dict(zip(rows.tolist(), cols.tolist(), strict=True))
    out: dict[str, Match] = {}
    for i, slot in enumerate(group):
        phrase = slots[slot]
        j = assigned.get(i)
        if j is None or cost[i, j] > max_cost:
            best = int(np.argmin(np.where(np.isfinite(cost[i]), cost[i], 1e9))) if free else None
            hint = (f"; closest instance {_describe(free[best])} costs {cost[i, best]:.2f} "
                    f"(limit {max_cost:g}){_looks_like(phrase, free[best], kb)}" if best is not None
                    else "; no instance is left for it")
            raise ObjectNotFound(phrase.text, f"no object in the scene matches {phrase.text!r} "
                                 f"(instances: {', '.join(_describe(c) for c in candidates) or 'none'}){hint}")
        out[slot] = Match(slot, nouns[(i, j)], free[j].mark, float(cost[i, j]))
    return out


def _eliminate(slot: str, phrase: NounPhrase, candidates: list[ObjectCandidate], kb: Knowledge,
               matches: dict[str, Match]) -> Match:
    """The one instance left for a phrase of unknown words (a marker or a held object is no candidate),
    flagged unverified; UnknownInstruction lists the instances when none or several are left."""
    from omnimanip_cli.reasoning.rules.parse import unknown_message

    taken = {m.mark for m in matches.values()}
    left = [c for c in candidates if c.mark not in taken and not floats(c)]
    if phrase.colour is not None:
        left = [c for c in left if kb.colour_of(c.color_name.lower()) == phrase.colour]
    if len(left) == 1:
        c = left[0]
        reason = (f"matched by elimination: {phrase.text!r} is not in the vocabulary and {_describe(c)} is the only "
                  "instance left once the known nouns were matched; its shape was not checked")
        return Match(slot, phrase.text, c.mark, 0.0, unverified=reason)
    detail = (f"it names no object I know ({phrase.text!r}) and {len(left)} instances are left to choose from "
              f"({', '.join(_describe(c) for c in left) or 'none'}; all instances: "
              f"{', '.join(_describe(c) for c in candidates) or 'none'})")
    raise UnknownInstruction(unknown_message(phrase.text, detail, kb))


def _place(slot: str, phrase: NounPhrase, candidates: list[ObjectCandidate], kb: Knowledge,
           matches: dict[str, Match], max_cost: float) -> Match | None:
    """The marker a place word names, or None: no marker seen. A marker is no ordinary object: a drawn
    marker floating above the plane, or a flat one (no taller than MARKER_HEIGHT) lying on it."""
    taken = {m.mark for m in matches.values()}
    best: tuple[float, ObjectCandidate] | None = None
    for c in candidates:
        if c.mark in taken or not (floats(c) or c.height <= MARKER_HEIGHT):
            continue
        value, _ = _phrase_cost(phrase, c, kb)
        value -= FLAGGED_COST if floats(c) else 0.0  # a drawn marker floats: no penalty for it
        if value <= max_cost and (best is None or value < best[0]):
            best = (value, c)
    if best is None:
        return None
    return Match(slot, phrase.nouns[0], best[1].mark, float(best[0]))
