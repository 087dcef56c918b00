"""The motion term's travel rules (reasoning/primitives/motions.py)."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.primitives import ObjectParts
from omnimanip_cli.reasoning.primitives.motions import _travel
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject


def _drawer(handle_reach: float, open_depth: float | None) -> PerceivedObject:
    obj = PerceivedObject("drawer", 1, np.zeros((0, 3)), np.zeros((0, 3), int), np.eye(4), np.ones(3), "none", False)
    obj.parts = ObjectParts(samples=np.zeros((0, 3)), extents=np.ones(3), handle_reach=handle_reach,
                            open_depth=open_depth, front=np.array([1.0, 0.0, 0.0]))
    return obj


RULE = {"rule": "handle_reach", "standoff": 0.035, "min": 0.02, "open_depth": True, "open_add": 0.01}


def test_a_push_goes_as_far_as_the_open_drawer_seen_reaches_when_the_handle_stands_out_less() -> None:
    travel, why = _travel(RULE, _drawer(0.043, 0.13))
    assert np.isclose(travel, 0.14) and "13.0 cm" in why


def test_a_push_keeps_the_handles_reach_when_no_open_part_is_seen_or_it_reaches_less() -> None:
    assert np.isclose(_travel(RULE, _drawer(0.20, None))[0], 0.165)
    assert np.isclose(_travel(RULE, _drawer(0.20, 0.14))[0], 0.165)
    assert np.isclose(_travel({**RULE, "open_depth": False}, _drawer(0.043, 0.13))[0], 0.02)
