"""Toy stages for testing the runner: deterministic outputs from config and inputs, optional slow write."""

from __future__ import annotations

import json
import os
import time

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.stages import registry
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.viz.recorder import Recorder


class ToyStage(Stage):
    def __init__(self, name: str, requires: tuple[str, ...], sections: tuple[str, ...]) -> None:
        self.name = name
        self.requires = requires
        self.sections = sections

    def run(self, ctx: StageContext) -> None:
        values = {s: ctx.config.section(s) for s in self.sections}
        upstream = {}
        for req in self.requires:
            p = ctx.run.root / req / "result.json"
            if p.exists():
                upstream[req] = json.loads(p.read_text())["digest"]
        digest = json.dumps([values, upstream], sort_keys=True)
        out = ctx.out / "result.json"
        slow = os.environ.get("TOY_SLOW_STAGE") == self.name
        with open(out, "w") as f:
            f.write('{"digest": ')
            f.flush()
            if slow:
                open(ctx.run.root / "toy_started", "w").close()
                time.sleep(60)
            f.write(json.dumps(digest) + "}")
        (ctx.run.root / "toy_calls.log").open("a").write(self.name + "\n")

    def log(self, run: RunDir, rec: Recorder) -> None:
        rec.text(f"/{self.name}/result", (run.stage_dir(self.name) / "result.json").read_text())


class FailingToyStage(ToyStage):
    """Writes a record, then fails (exit 1); with ``keep`` the record replaces the stage's folder."""

    keep = False

    def run(self, ctx: StageContext) -> None:
        from omnimanip_cli.errors import StageFailed

        (ctx.out / "record.json").write_text('{"tried": 3}')
        raise StageFailed(f"toy stage {self.name} failed on purpose", keep_outputs=self.keep)


def install(monkeypatch=None) -> None:
    """Replace the first four stages by toys, primitives failing (with a pytest monkeypatch, or in a subprocess)."""
    import importlib

    toys = {
        "segment": ToyStage("segment", ("observation",), ("segment",)),
        "mesh": ToyStage("mesh", ("observation", "segment"), ("mesh",)),
        "canonicalize": ToyStage("canonicalize", ("segment", "mesh"), ("canonicalize",)),
        "primitives": FailingToyStage("primitives", ("canonicalize",), ("primitives",)),
    }
    for name, toy in toys.items():
        module = importlib.import_module(f"omnimanip_cli.stages.{name}")
        if monkeypatch is not None:
            monkeypatch.setattr(module, "STAGE", toy)
        else:
            module.STAGE = toy
    assert registry.get_stage("segment") is toys["segment"]
