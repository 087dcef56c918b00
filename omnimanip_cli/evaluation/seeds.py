"""Seed discipline: which scene seeds may be tuned on and which only report.

- Tuning and tests use seeds below 10000 (``TUNING``): look at them as often as you like.
- Reported figures (README tables, issue notes) use reporting seeds 10000-10999 (``REPORTING``). No
  commit tunes on them: change code on tuning seeds, then measure once on reporting seeds and write
  the command and the seeds beside the number. A figure measured after tuning on the seeds it reports
  says more than it measures.

Every evaluation record names the set its seeds came from (``seed_set``), so a table built from a
mix is visible as one.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Literal

TUNING = range(0, 10_000)
REPORTING = range(10_000, 11_000)

SeedSet = Literal["tuning", "reporting", "mixed", "other"]


def seed_set(seeds: Iterable[int]) -> SeedSet:
    """'tuning' or 'reporting' when every seed lies in that range, 'mixed' when they span both,
    'other' for seeds outside both (negative, or 11000 and above)."""
    kinds = {"tuning" if s in TUNING else "reporting" if s in REPORTING else "other" for s in seeds}
    if len(kinds) == 1:
        return kinds.pop()  # type: ignore[return-value]
    return "other" if "other" in kinds else "mixed"


def reporting_seeds(count: int, start: int = REPORTING.start) -> list[int]:
    """``count`` consecutive reporting seeds from ``start``."""
    seeds = list(range(start, start + count))
    if not seeds or seed_set(seeds) != "reporting":
        raise ValueError(f"{count} seeds from {start} are not all reporting seeds "
                         f"({REPORTING.start}-{REPORTING.stop - 1})")
    return seeds


def seed_text(seeds: list[int]) -> str:
    """[10000, ..., 10009] -> '10000-10009'; anything else as a comma list."""
    if seeds and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])
    return ",".join(map(str, seeds))
