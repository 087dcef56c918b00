"""DIR/report.json: every trial the benchmark has finished in DIR, and the commands that ran them.

Trials are keyed by task, seed and config hash (``conditions.trial_key``): a finished one (``done`` or
``not_applicable``) is skipped when the same command runs again, a ``lost`` one is retried. Only the driver
writes this file, atomically, after every trial, so an interrupted benchmark loses at most the trials in flight.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omnimanip_cli.artifacts.io import dumps_json, write_text_atomic
from omnimanip_cli.errors import BadInputError

SCHEMA = "omnimanip/bench-report"
VERSION = 1
FINISHED = ("done", "not_applicable")


@dataclass
class Ledger:
    trials: dict[str, dict[str, Any]] = field(default_factory=dict)
    lost: dict[str, dict[str, Any]] = field(default_factory=dict)
    runs: list[dict[str, Any]] = field(default_factory=list)  # one entry per command that ran here
    tables: list[dict[str, Any]] = field(default_factory=list)

    @classmethod
    def load(cls, path: Path) -> Ledger:
        if not path.is_file():
            return cls()
        import json

        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise BadInputError(path, f"not readable JSON ({e})") from e
        if not isinstance(data, dict) or data.get("schema") != SCHEMA:
            raise BadInputError(path, f"not a benchmark report (schema should be {SCHEMA!r})", field="schema")
        if not isinstance(data.get("trials"), list):
            raise BadInputError(path, "trials must be a list", field="trials")
        ledger = cls(runs=list(data.get("runs", [])))
        for i, r in enumerate(data["trials"]):
            if not isinstance(r, dict) or not {"key", "task", "seed", "status"} <= r.keys():
                raise BadInputError(path, "a trial needs key, task, seed and status", field=f"trials[{i}]")
            ledger.trials[r["key"]] = r
        for r in data.get("lost", []):
            ledger.lost[r["key"]] = r
        return ledger

    def finished(self) -> set[str]:
        return {k for k, r in self.trials.items() if r.get("status") in FINISHED}

    def add(self, record: dict[str, Any]) -> None:
        key = record["key"]
        if record.get("status") == "lost":
            self.lost[key] = record
        else:
            self.lost.pop(key, None)
            self.trials[key] = record

    def records(self) -> list[dict[str, Any]]:
        return list(self.trials.values())

    def to_json(self) -> dict[str, Any]:
        return {"schema": SCHEMA, "version": VERSION, "runs": self.runs, "tables": self.tables,
                "trials": self.records(), "lost": list(self.lost.values())}

    def save(self, path: Path, *copies: Path) -> None:
        text = dumps_json(self.to_json())
        for p in (path, *copies):
            p.parent.mkdir(parents=True, exist_ok=True)
            write_text_atomic(p, text)
