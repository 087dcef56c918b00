"""The Python API: run the execute stage of a planned run in an environment the caller brings.

    import omnimanip_cli
    result = omnimanip_cli.execute("runs/pour3", my_robot)   # my_robot implements environment.Environment
    print(result.success, result.judged_by, [s.outcome for s in result.stages])

The run must have been planned up to solve (``omnimanip run RUN --to solve``); the environment must be
in the state the observation shows. Re-plans observe it afresh and run segment..solve again.
"""

from __future__ import annotations

from pathlib import Path

from omnimanip_cli.artifacts.models import ExecutionArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.environment.protocol import Environment
from omnimanip_cli.errors import StageFailed


def execute(run_dir: Path | str, env: Environment, *, config: Path | None = None,
            overrides: list[str] | tuple[str, ...] = ()) -> ExecutionArtifact:
    """Execute RUN's plan in ``env`` (``execute.backend=python``) and return execution.json.

    Returns the record also when the execution failed (``success`` false, a stage's outcome
    ``failure``); raises StageFailed when the stage could not start (nothing planned, bad artifacts)."""
    from omnimanip_cli import runner

    run = RunDir(Path(run_dir))
    run.require_observation()
    cfg = runner.config_for_run(run, config, ["execute.backend=python", *overrides])
    with runner.locked(run):
        results = runner.run_pipeline(run, cfg, ["execute"], force=True, environment=lambda: env)
    rec = run.read_manifest().stages.get("execute")
    if rec is None or (rec.status != "done" and not rec.outputs):
        raise StageFailed(results[-1].error if results else "execute did not run")
    return read_artifact(run.stage_dir("execute") / "execution.json", ExecutionArtifact)
