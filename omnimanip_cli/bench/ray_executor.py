"""``--executor ray``: the same trials as Ray tasks, on a cluster (``--ray-address``) or a local Ray.

Ray is an optional extra (``pip install -e .[ray]``). Each trial is one task asking for one CPU; Ray's own
retries are off so that the driver counts attempts: a task whose worker or node died is submitted once more,
lost twice it comes back as a ``lost`` record. Records come back as task results and only the driver writes
the report. On a cluster every node needs the same omnimanip installed (and ``MUJOCO_GL=egl`` for headless
rendering); a trial's run directory is written on the node that ran it (``--keep`` applies there).
"""

from __future__ import annotations

import os
from typing import Any

from omnimanip_cli.bench.conditions import TrialSpec
from omnimanip_cli.bench.executors import MAX_ATTEMPTS, ExecutorError, OnDone, TrialFn, _guarded, lost_record

INSTALL_HINT = "ray is not installed: pip install -e '.[ray]' (or pip install 'ray>=2.58')"


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise ExecutorError(INSTALL_HINT) from e
    return ray


def _run_one(trial_fn: TrialFn, spec: TrialSpec) -> dict[str, Any]:
    record = _guarded(trial_fn, spec)
    return {**record, "worker": f"{os.uname().nodename} pid {os.getpid()}"}


def _lost_errors(ray: Any) -> tuple[type[BaseException], ...]:
    ex = ray.exceptions
    names = ("WorkerCrashedError", "NodeDiedError", "ObjectLostError", "OwnerDiedError", "LocalRayletDiedError",
             "RaySystemError", "TaskUnschedulableError", "ActorDiedError")
    return tuple(getattr(ex, n) for n in names if hasattr(ex, n))


def run_ray(specs: list[TrialSpec], trial_fn: TrialFn, on_done: OnDone, address: str | None = None,
            num_cpus: int | None = None) -> None:
    """Submit every trial at once (Ray schedules them on free CPUs); report each as it finishes."""
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        env = {"env_vars": {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "OMP_NUM_THREADS": "1"}}
        try:
            if address:
                ray.init(address=address, runtime_env=env, log_to_driver=False)
            else:
                ray.init(num_cpus=num_cpus, runtime_env=env, include_dashboard=False, log_to_driver=False)
        except Exception as e:  # noqa: BLE001 -- ConnectionError, RuntimeError ...: all say the cluster is not there
            raise ExecutorError(f"ray: cannot start or reach a cluster at {address or 'a new local instance'}: "
                                f"{e}") from e
        started = True
    remote = ray.remote(num_cpus=1, max_retries=0)(_run_one)
    lost = _lost_errors(ray)
    pending: dict[Any, tuple[TrialSpec, int]] = {remote.remote(trial_fn, s): (s, 1) for s in specs}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            ref = ready[0]
            spec, attempt = pending.pop(ref)
            try:
                record = ray.get(ref)
            except lost as e:
                if attempt < MAX_ATTEMPTS:
                    pending[remote.remote(trial_fn, spec)] = (spec, attempt + 1)
                else:
                    on_done(spec, lost_record(spec, attempt, f"{type(e).__name__}: {str(e).splitlines()[0]}"))
                continue
            except ray.exceptions.RayTaskError as e:  # the task raised outside the guard (unpickling ...)
                from omnimanip_cli.bench.records import crash_record

                record = crash_record(spec, e)
            on_done(spec, {**record, "attempts": attempt})
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()
