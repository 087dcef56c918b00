import pytest

from omnimanip_cli.sim.errors import UnknownTaskError
from omnimanip_cli.sim.tasks import TASK_ORDER, get_task, task_ids, tasks
from omnimanip_cli.sim.tasks.base import Task, register_task


def test_registered_ids_are_from_tasks_md_and_ordered() -> None:
    ids = task_ids()
    assert {"pick_cup_on_dish", "recycle_battery"} <= set(ids)
    known = [i for i in ids if i in TASK_ORDER]
    assert known == sorted(known, key=TASK_ORDER.index)
    for tid, cls in tasks().items():
        assert issubclass(cls, Task) and cls.id == tid and cls.instruction


def test_unknown_id_lists_known_ones() -> None:
    with pytest.raises(UnknownTaskError) as info:
        get_task("make_coffee")
    assert "make_coffee" in str(info.value) and "pick_cup_on_dish" in str(info.value)


def test_register_requires_id_and_instruction() -> None:
    class Nameless(Task):
        def build(self, rng):  # pragma: no cover
            raise NotImplementedError

        def success(self, state, scene):  # pragma: no cover
            return False

        def oracle(self, env, gt):  # pragma: no cover
            return None

    with pytest.raises(TypeError, match="id"):
        register_task(Nameless)
