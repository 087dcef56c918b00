"""Where trials run: in this process, in N local worker processes, or as Ray tasks on a cluster.

Every executor takes the trials to run and a trial function (``records.run_spec`` by default; tests hand in
stubs) and reports each trial's record to ``on_done`` in the driver as it finishes; only the driver writes
the report. A trial whose worker is lost (the process died, the node went away) is retried once; lost twice,
it comes back as a record with status ``lost`` (not counted as a measurement; the next run retries it).

Local workers are spawned processes (each imports its own MuJoCo and renderer; nothing is shared but the
trial's spec and its record) with their math libraries limited to their share of the cores, so N workers
do not oversubscribe the machine.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from omnimanip_cli.bench.conditions import TrialSpec

TrialFn = Callable[[TrialSpec], dict[str, Any]]
OnDone = Callable[[TrialSpec, dict[str, Any]], None]
MAX_ATTEMPTS = 2  # a lost trial is retried once
THREAD_VARS = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS",
               "LP_NUM_THREADS")  # LP: Mesa llvmpipe, the headless EGL renderer's threads


class ExecutorError(RuntimeError):
    """The executor cannot run at all (Ray missing, cluster unreachable)."""


def lost_record(spec: TrialSpec, attempts: int, why: str) -> dict[str, Any]:
    return {**spec.describe(), "key": spec.key, "status": "lost", "success": False, "attempts": attempts,
            "reason": f"worker lost {attempts} times: {why}"[:200], "run_dir": spec.run_dir}


def _guarded(trial_fn: TrialFn, spec: TrialSpec) -> dict[str, Any]:
    from omnimanip_cli.bench.records import crash_record

    try:
        return trial_fn(spec)
    except Exception as e:  # noqa: BLE001 -- a stub or harness error is that trial's, not the benchmark's
        return crash_record(spec, e)


def run_inline(specs: list[TrialSpec], trial_fn: TrialFn, on_done: OnDone) -> None:
    """One trial after another in this process (``--workers 1``)."""
    for spec in specs:
        on_done(spec, {**_guarded(trial_fn, spec), "attempts": 1, "worker": f"pid {os.getpid()}"})


def limit_threads(threads: int) -> None:
    """This process's share of the cores for the math libraries (before they start their pools)."""
    for var in THREAD_VARS:
        os.environ[var] = str(threads)
    try:
        import torch

        torch.set_num_threads(threads)
    except ImportError:  # pragma: no cover -- torch is a dependency
        pass


def _worker_main(conn: Connection, trial_fn: TrialFn, threads: int) -> None:
    limit_threads(threads)
    while True:
        try:
            spec = conn.recv()
        except EOFError:
            return
        if spec is None:
            return
        conn.send(_guarded(trial_fn, spec))


def _receive(conn: Connection) -> dict[str, Any] | None:
    try:
        return conn.recv() if conn.poll() else None
    except (EOFError, OSError):
        return None


@dataclass
class _Worker:
    process: Any  # multiprocessing.context.SpawnProcess
    conn: Connection
    spec: TrialSpec | None = None


def run_processes(specs: list[TrialSpec], trial_fn: TrialFn, on_done: OnDone, workers: int) -> None:
    """``workers`` spawned processes, each given one trial at a time; a dead worker is replaced."""
    ctx = mp.get_context("spawn")
    threads = max(1, (os.cpu_count() or 1) // workers)
    queue: deque[TrialSpec] = deque(specs)
    attempts: dict[str, int] = {}
    pool: list[_Worker] = []

    def start() -> _Worker:
        parent, child = ctx.Pipe()
        p = ctx.Process(target=_worker_main, args=(child, trial_fn, threads), daemon=True)
        p.start()
        child.close()
        return _Worker(p, parent)

    def assign(w: _Worker) -> None:
        w.spec = queue.popleft()
        attempts[w.spec.key] = attempts.get(w.spec.key, 0) + 1
        w.conn.send(w.spec)

    try:
        pool = [start() for _ in range(min(workers, len(queue)))]
        for w in pool:
            assign(w)
        while any(w.spec is not None for w in pool):
            busy = [w for w in pool if w.spec is not None]
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            for w in busy:
                if w.conn not in ready and w.process.sentinel not in ready:
                    continue
                record = _receive(w.conn)
                if record is None and w.process.is_alive():
                    continue  # woken by an end of file whose process is not reaped yet
                spec, w.spec = w.spec, None
                assert spec is not None
                n = attempts[spec.key]
                if record is not None:
                    on_done(spec, {**record, "attempts": n, "worker": f"pid {w.process.pid}"})
                else:  # the process died mid-trial
                    why = f"process {w.process.pid} exited with code {w.process.exitcode}"
                    w.conn.close()
                    if n < MAX_ATTEMPTS:
                        queue.appendleft(spec)
                    else:
                        on_done(spec, lost_record(spec, n, why))
                    if queue:
                        pool[pool.index(w)] = w = start()
                if queue and w.process.is_alive():
                    assign(w)
    finally:
        for w in pool:
            try:
                w.conn.send(None)
            except OSError:  # a dead worker's pipe
                pass
        for w in pool:
            w.process.join(timeout=10)
            if w.process.is_alive():
                w.process.terminate()


def run_local(specs: list[TrialSpec], trial_fn: TrialFn, on_done: OnDone, workers: int = 1) -> None:
    if workers <= 1:
        run_inline(specs, trial_fn, on_done)
    else:
        run_processes(specs, trial_fn, on_done, workers)
