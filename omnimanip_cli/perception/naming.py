"""Object labels and the file names made from them.

A label is spelled the same in every artifact (``recycling bin`` in task_plan.json, meshes.json and
poses.json); only file names are made file-safe and unique (``recycling_bin.ply``, ``cup_2``,
``instance_3``).
"""

from __future__ import annotations

import re


def safe_name(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_-]+", "_", text.strip()).strip("_").lower()
    return name or "object"


def object_names(labels: dict[int, str | None]) -> dict[int, str]:
    """Instance id -> name: the label made file-safe, ``instance_<id>`` without one, ids added to repeats."""
    out: dict[int, str] = {}
    used: set[str] = set()
    for iid in sorted(labels):
        label = labels[iid]
        name = safe_name(label) if label else f"instance_{iid}"
        if name in used:
            name = f"{name}_{iid}"
        used.add(name)
        out[iid] = name
    return out
