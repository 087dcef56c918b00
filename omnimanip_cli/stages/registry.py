"""The seven stages in their fixed order."""

from __future__ import annotations

import importlib

from omnimanip_cli.stages.base import Stage

STAGE_ORDER: tuple[str, ...] = ("segment", "mesh", "canonicalize", "primitives", "rrc", "solve", "execute")


def get_stage(name: str) -> Stage:
    if name not in STAGE_ORDER:
        raise KeyError(name)
    module = importlib.import_module(f"omnimanip_cli.stages.{name}")
    return module.STAGE


def all_stages() -> list[Stage]:
    return [get_stage(n) for n in STAGE_ORDER]
