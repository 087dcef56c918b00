"""Backend registry: a plain dict per stage (or per seat, e.g. "reasoner"), name -> factory.

Built-in backends register on import of their stage module; third parties add theirs through the
``omnimanip.backends`` entry point group, whose callables receive ``register``. A backend that reads
the simulator's privileged RUN/sim/ says so when it registers (``reads_sim=True``): the runner then
hashes RUN/sim/ as one of the stage's inputs, whatever the backend or its config key is called.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import metadata
from typing import Any

from omnimanip_cli.errors import BadInputError

Factory = Callable[..., Any]
BACKENDS: dict[str, dict[str, Factory]] = {}
READS_SIM: set[tuple[str, str]] = set()  # (seat, name) of the backends that read RUN/sim/
_entry_points_loaded = False


def register(seat: str, name: str, *, reads_sim: bool = False) -> Callable[[Factory], Factory]:
    def deco(factory: Factory) -> Factory:
        BACKENDS.setdefault(seat, {})[name] = factory
        if reads_sim:
            READS_SIM.add((seat, name))
        else:
            READS_SIM.discard((seat, name))
        return factory

    return deco


def reads_sim(seat: str, name: str) -> bool:
    """Whether the backend registered as ``name`` for ``seat`` reads RUN/sim/ (False when unknown)."""
    if name not in BACKENDS.get(seat, {}):
        _load_entry_points()
    return (seat, name) in READS_SIM


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in metadata.entry_points(group="omnimanip.backends"):
        ep.load()(register)


def get_backend(seat: str, name: str) -> Factory:
    table = BACKENDS.get(seat, {})
    if name not in table:
        _load_entry_points()
        table = BACKENDS.get(seat, {})
    if name not in table:
        known = ", ".join(sorted(table)) or "none"
        raise BadInputError(None, f"unknown {seat} backend {name!r} (known: {known})", field=f"{seat}.backend")
    return table[name]
