"""The task registry: task id -> Task class.

Task modules in this package register themselves with ``@register_task``; this module imports every
module of the package on first use, so adding a task is adding a file, nothing to edit here.
A module that fails to import is skipped with a warning (and reported by ``import_errors()``),
so one broken task does not take the suite down.
"""

from __future__ import annotations

import importlib
import pkgutil
import warnings

from omnimanip_cli.sim.errors import UnknownTaskError
from omnimanip_cli.sim.tasks.base import _REGISTRY, Task, TaskScene, register_task

__all__ = ["TASK_ORDER", "Task", "TaskScene", "get_task", "import_errors", "register_task", "task_ids", "tasks"]

# The ids of TASKS.md, in its order; listing follows it, unknown extras come after.
TASK_ORDER = (
    "pour_tea", "insert_flower", "insert_pen", "recycle_battery", "pick_cup_on_dish", "fit_lid",
    "open_drawer", "close_drawer", "hammer_button", "press_red_button", "close_laptop", "open_jar",
)

_NOT_TASK_MODULES = {"base"}
_errors: dict[str, str] = {}
_discovered = False


def _discover() -> None:
    global _discovered
    if _discovered:
        return
    _discovered = True
    for info in pkgutil.iter_modules(__path__):
        if info.name in _NOT_TASK_MODULES or info.name.startswith("_"):
            continue
        try:
            importlib.import_module(f"{__name__}.{info.name}")
        except Exception as exc:  # a broken task module must not hide the others
            _errors[info.name] = f"{type(exc).__name__}: {exc}"
            warnings.warn(f"sim task module {info.name!r} failed to import: {exc}", stacklevel=2)


def tasks() -> dict[str, type[Task]]:
    """Registered tasks, TASKS.md order first."""
    _discover()
    order = {tid: i for i, tid in enumerate(TASK_ORDER)}
    return dict(sorted(_REGISTRY.items(), key=lambda kv: (order.get(kv[0], len(order)), kv[0])))


def task_ids() -> list[str]:
    return list(tasks())


def get_task(task_id: str) -> Task:
    """A fresh instance of the task ``task_id``; UnknownTaskError lists the known ids."""
    registry = tasks()
    if task_id not in registry:
        known = ", ".join(registry) or "(none)"
        raise UnknownTaskError(f"unknown task id {task_id!r}; known tasks: {known}")
    return registry[task_id]()


def import_errors() -> dict[str, str]:
    """Task modules that failed to import, with the error."""
    _discover()
    return dict(_errors)
