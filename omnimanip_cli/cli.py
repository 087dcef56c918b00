"""The `omnimanip` command line: commands only, no algorithms."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import typer

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.errors import ArtifactError, BadInputError
from omnimanip_cli.stages.registry import STAGE_ORDER

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="OmniManip toolchain: RGB-D + instruction -> stage artifacts -> robot actions.")

ConfigOpt = typer.Option(None, "--config", help="YAML config file (default: RUN/config.yaml, else defaults)")
SetOpt = typer.Option(None, "--set", help="override, e.g. --set segment.backend=oracle (repeatable)")


def _fail(e: Exception) -> None:
    typer.echo(f"error: {e}", err=True)
    raise typer.Exit(code=getattr(e, "exit_code", 2))


def _progress_printer() -> callable:
    interactive = sys.stderr.isatty()

    def show(msg: str) -> None:
        if interactive:
            typer.echo(f"\r\033[K  {msg}", nl=False, err=True)
        else:
            typer.echo(f"  {msg}", err=True)

    return show


def _report(result, why: str) -> None:
    from omnimanip_cli.runner import StageRun

    r: StageRun = result
    if sys.stderr.isatty():
        typer.echo("\r\033[K", nl=False, err=True)
    if r.outcome == "up_to_date":
        typer.echo(f"{r.stage:13s} up to date")
    elif r.outcome == "ran":
        typer.echo(f"{r.stage:13s} done in {r.duration_s:.2f} s ({why})")
    else:
        typer.echo(f"{r.stage:13s} FAILED after {r.duration_s:.2f} s: {r.error}", err=True)


def _record_if_enabled(run: RunDir, config) -> None:
    if config.viz.enabled:
        from omnimanip_cli.recording import write_recording

        write_recording(run)


def _run_stages(run_dir: Path, stages: list[str], config_file: Path | None, overrides: list[str] | None,
                force: bool = False, force_from: str | None = None) -> None:
    from omnimanip_cli import runner
    from omnimanip_cli.artifacts.io import write_text_atomic
    from omnimanip_cli.config import dump_config

    run = RunDir(run_dir)
    try:
        run.require_observation()
        config = runner.config_for_run(run, config_file, overrides or [])
        with runner.locked(run):
            write_text_atomic(run.config_path, dump_config(config))
            runner.refresh_stamps(run, config)
            results = runner.run_pipeline(run, config, stages, force=force, force_from=force_from,
                                          progress=_progress_printer(), on_stage=_report,
                                          record=_record_if_enabled)
    except ArtifactError as e:
        _fail(e)
    if any(r.stage == "execute" and r.outcome != "up_to_date" for r in results):
        _print_execution(run)
    failed = [r for r in results if r.outcome == "failed"]
    if failed:
        raise typer.Exit(code=failed[0].exit_code or 1)


def _print_execution(run: RunDir) -> None:
    from omnimanip_cli.artifacts.models import ExecutionArtifact
    from omnimanip_cli.artifacts.store import read_artifact

    path = run.stage_dir("execute") / "execution.json"
    if not path.is_file():
        return
    ex = read_artifact(path, ExecutionArtifact)
    verdict = {True: "SUCCESS", False: "FAILURE", None: "not judged"}[ex.success]
    stages = ", ".join(f"{s.stage_index} {s.action} {s.outcome}" for s in ex.stages)
    typer.echo(f"execution: {verdict} (judged by {ex.judged_by}; stages: {stages}; {ex.replans} re-plans, "
               f"{ex.resolves} re-targets; {ex.sim_seconds or 0:.1f} s simulated in {ex.seconds:.1f} s)")


@app.command()
def run(
    run_dir: Path = typer.Argument(..., help="run directory holding observation/ (with --out: an observation folder)"),
    out: Path | None = typer.Option(None, "--out", help="copy the observation folder RUN_DIR into a new run here"),
    config: Path | None = ConfigOpt,
    set_: list[str] | None = SetOpt,
    from_stage: str | None = typer.Option(None, "--from", help="force stages from this one on"),
    to_stage: str | None = typer.Option(None, "--to", help="stop after this stage"),
    force: bool = typer.Option(False, "--force", help="rerun every selected stage"),
) -> None:
    """Run the stages in order, skipping those that are up to date."""
    from omnimanip_cli.runner import select_stages

    try:
        stages = select_stages(from_stage, to_stage)
        if out is not None:
            src = run_dir / "observation" if (run_dir / "observation" / "task.json").is_file() else run_dir
            if not (src / "task.json").is_file():
                raise BadInputError(src / "task.json", "not an observation folder")
            if (out / "observation").exists():
                raise BadInputError(out / "observation", "already exists; run in place with `omnimanip run OUT`")
            shutil.copytree(src, out / "observation")
            run_dir = out
    except ArtifactError as e:
        _fail(e)
    _run_stages(run_dir, stages, config, set_, force=force, force_from=from_stage)


def _stage_command(name: str) -> None:
    def command(
        run_dir: Path = typer.Argument(..., help="run directory"),
        config: Path | None = ConfigOpt,
        set_: list[str] | None = SetOpt,
        force: bool = typer.Option(False, "--force", help="rerun even when up to date"),
    ) -> None:
        _run_stages(run_dir, [name], config, set_, force=force)

    command.__doc__ = f"Run the `{name}` stage on RUN (skipped when up to date)."
    app.command(name=name)(command)


for _name in STAGE_ORDER:
    _stage_command(_name)


@app.command()
def status(
    run_dir: Path = typer.Argument(..., help="run directory"),
    config: Path | None = ConfigOpt,
    set_: list[str] | None = SetOpt,
    stamps: bool = typer.Option(False, "--stamps", help="refresh RUN/.stamps for make, print nothing"),
) -> None:
    """A table of the stages: status, up to date or stale and why, duration."""
    from rich.console import Console
    from rich.table import Table

    from omnimanip_cli import runner
    from omnimanip_cli.stages.registry import get_stage

    run = RunDir(run_dir)
    try:
        run.require_observation()
        cfg = runner.config_for_run(run, config, set_ or [])
        if stamps:
            runner.refresh_stamps(run, cfg)
            return
        manifest = run.read_manifest()
    except ArtifactError as e:
        _fail(e)
    table = Table(title=f"run {run_dir}")
    for col in ("stage", "status", "backend", "state", "duration"):
        table.add_column(col)
    for name in STAGE_ORDER:
        rec = manifest.stages.get(name)
        state = runner.check_stage(run, get_stage(name), cfg, manifest)
        table.add_row(name, rec.status if rec else "-", (rec.backend or "-") if rec else "-",
                      "up to date" if not state.stale else f"stale: {state.reason}",
                      f"{rec.duration_s:.2f} s" if rec and rec.duration_s is not None else "-")
    Console(width=120).print(table)


@app.command()
def validate(run_dir: Path = typer.Argument(..., help="run directory")) -> None:
    """Check every artifact of RUN against its schema, and the observation's arrays."""
    from omnimanip_cli.artifacts.validation import validate_run

    try:
        checked = validate_run(RunDir(run_dir))
    except ArtifactError as e:
        _fail(e)
    for line in checked:
        typer.echo(f"ok  {line}")
    typer.echo(f"{len(checked)} artifacts valid")


@app.command()
def view(
    run_dir: Path = typer.Argument(..., help="run directory"),
    save: bool = typer.Option(False, "--save", help="write RUN/recording.rrd instead of opening a viewer"),
) -> None:
    """Open the run in rerun (or write RUN/recording.rrd with --save)."""
    from omnimanip_cli.recording import write_recording

    run = RunDir(run_dir)
    try:
        run.require_observation()
        path = write_recording(run, spawn=not save)
    except ArtifactError as e:
        _fail(e)
    if path is not None:
        typer.echo(f"wrote {path} (open it with: rerun {path})")


@app.command()
def schemas(
    write: bool = typer.Option(False, "--write", help="regenerate schemas/<name>.v1.json"),
    check: bool = typer.Option(False, "--check", help="exit 1 when schemas/ differs from the code"),
    directory: Path = typer.Option(Path("schemas"), "--dir", help="schemas folder"),
) -> None:
    """Generate or check the JSON Schemas of the artifact models."""
    from omnimanip_cli.artifacts.schemas import check_schemas, write_schemas

    if write:
        for p in write_schemas(directory):
            typer.echo(f"wrote {p}")
    if check or not write:
        drift = check_schemas(directory)
        if drift:
            for d in drift:
                typer.echo(f"drift: {d}", err=True)
            typer.echo("run `omnimanip schemas --write` and commit schemas/", err=True)
            raise typer.Exit(code=1)
        typer.echo("schemas up to date")


@app.command()
def init(
    run_dir: Path = typer.Argument(..., help="new run directory"),
    rgb: list[Path] = typer.Option(..., "--rgb", help="RGB image (PNG/JPEG), one per camera"),
    depth: list[Path] = typer.Option(..., "--depth", help="depth: 16-bit PNG in mm, or NPY/NPZ in metres"),
    camera: list[Path] = typer.Option(..., "--camera", help="camera JSON: K, T_world_cam (OpenCV axes), width, height"),
    instruction: str = typer.Option(..., "--instruction", help="the task, e.g. 'pour tea into the cup'"),
    camera_name: list[str] | None = typer.Option(None, "--camera-name",
                                                 help="names of the cameras (default cam0, cam1, ...)"),
    depth_scale: float | None = typer.Option(None, "--depth-scale",
                                             help="metres per depth unit (default 0.001 for PNG, 1 for NPY/NPZ)"),
    robot_depth: list[Path] | None = typer.Option(
        None, "--robot-depth", help="optional, one per camera: the robot alone rendered from its model at its "
        "joint state (depth file form, 0 = no robot part); segment removes the readings on it"),
) -> None:
    """Bring your own capture: write RUN/observation/ from RGB-D files and camera models."""
    from omnimanip_cli.artifacts.capture_import import import_capture

    try:
        obs_dir = import_capture(run_dir, rgb, depth, camera, instruction, camera_name, depth_scale, robot_depth)
    except ArtifactError as e:
        _fail(e)
    typer.echo(f"wrote {obs_dir}; next: omnimanip run {run_dir}")


from omnimanip_cli.bench.commands import bench_app  # noqa: E402  (sub-apps mount after the commands)
from omnimanip_cli.evaluation.commands import eval_app  # noqa: E402
from omnimanip_cli.reasoning.commands import reasoner_app  # noqa: E402
from omnimanip_cli.sim.commands import sim_app  # noqa: E402

app.add_typer(sim_app, name="sim", help="The simulated task suite: list, capture, render, oracle, bench.")
app.add_typer(eval_app, name="eval", help="Measure the stages against simulator ground truth.")
app.add_typer(reasoner_app, name="reasoner", help="Check the configured reasoner.")
app.add_typer(bench_app, name="bench", help="Benchmarks: end-to-end trials, the solver, reports.")


def main() -> None:
    try:
        app()
    except BadInputError as e:  # raised outside a command's own handling
        typer.echo(f"error: {e}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
