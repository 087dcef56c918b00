"""The benchmark driver: skip finished trials, run the rest on an executor, record, report.

``run_benchmark`` loads DIR/report.json (the ledger), runs the trials of the matrix it does not hold yet
(keyed by task, seed and config hash) locally (``workers`` processes) or on Ray, adds each record to the
ledger and rewrites report.json as it arrives, and writes report.md and the plots at the end (also when
interrupted). Workers only return records; nothing but this driver writes DIR/report.json.
"""

from __future__ import annotations

import datetime
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from omnimanip_cli.bench import records
from omnimanip_cli.bench.conditions import TrialSpec
from omnimanip_cli.bench.executors import OnDone, TrialFn, run_local
from omnimanip_cli.bench.report import REPORT_JSON, write_report
from omnimanip_cli.bench.store import Ledger

EXECUTORS = ("local", "ray")


def run_benchmark(specs: list[TrialSpec], out_dir: Path, *, executor: str = "local", workers: int = 1,
                  ray_address: str | None = None, trial_fn: TrialFn | None = None, command: str = "",
                  json_copy: Path | None = None, on_record: Callable[[dict[str, Any]], None] = lambda r: None,
                  on_plan: Callable[[int, int], None] = lambda todo, skipped: None) -> dict[str, Any]:
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    out_dir = Path(out_dir)
    trial_fn = trial_fn or records.run_spec  # looked up now: tests replace it
    ledger = Ledger.load(out_dir / REPORT_JSON)
    finished = ledger.finished()
    todo = [s for s in specs if s.key not in finished]
    on_plan(len(todo), len(specs) - len(todo))
    run = {"command": command, "executor": executor, "workers": workers, "ray_address": ray_address,
           "started": datetime.datetime.now().isoformat(timespec="seconds"), "trials": len(specs),
           "skipped": len(specs) - len(todo), "ran": 0, "seconds": 0.0}
    ledger.runs.append(run)
    copies = (json_copy,) if json_copy is not None else ()
    t0 = time.perf_counter()

    def on_done(spec: TrialSpec, record: dict[str, Any]) -> None:
        ledger.add(record)
        run["ran"] += 1
        run["seconds"] = round(time.perf_counter() - t0, 1)
        ledger.save(out_dir / REPORT_JSON, *copies)
        on_record(record)

    done: OnDone = on_done
    try:
        if executor == "ray":
            from omnimanip_cli.bench.ray_executor import run_ray

            run_ray(todo, trial_fn, done, address=ray_address, num_cpus=workers if not ray_address else None)
        else:
            run_local(todo, trial_fn, done, workers=workers)
    finally:
        run["seconds"] = round(time.perf_counter() - t0, 1)
        written = write_report(out_dir, ledger, *copies)
    return {"ledger": ledger, "ran": run["ran"], "skipped": run["skipped"], "seconds": run["seconds"], **written}


def rebuild_report(out_dir: Path) -> dict[str, Any]:
    """``bench report DIR``: the tables, report.md and the plots again from DIR/report.json."""
    out_dir = Path(out_dir)
    path = out_dir / REPORT_JSON
    if not path.is_file():
        from omnimanip_cli.errors import BadInputError

        raise BadInputError(path, "no benchmark report here (run omnimanip bench --out DIR first)")
    ledger = Ledger.load(path)
    return {"ledger": ledger, **write_report(out_dir, ledger)}
