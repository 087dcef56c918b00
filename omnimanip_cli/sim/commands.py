"""The ``omnimanip sim`` sub-app: list, capture, render, oracle, bench. Commands only, no algorithms."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from omnimanip_cli.sim.errors import SimConfigError, UnknownTaskError

sim_app = typer.Typer(help="The simulated task suite: list, capture, render, oracle, bench.", no_args_is_help=True)


def _bad_input(message: str) -> typer.Exit:
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code=2)


def _check_task(task_id: str) -> None:
    from omnimanip_cli.sim.tasks import get_task

    try:
        get_task(task_id)
    except UnknownTaskError as exc:
        raise _bad_input(f"task: {exc}") from None


def _size(text: str) -> tuple[int, int]:
    from omnimanip_cli.sim.cameras import parse_size

    try:
        return parse_size(text)
    except SimConfigError as exc:
        raise _bad_input(str(exc)) from None


def _check_elevation(elevation: float) -> None:
    if not 0.0 <= elevation <= 90.0:
        raise _bad_input(f"elevation: {elevation} deg is outside 0..90")


@sim_app.command("list")
def list_tasks(as_json: bool = typer.Option(False, "--json", help="JSON list of {id, instruction}.")) -> None:
    """Registered tasks: id and instruction."""
    from omnimanip_cli.sim.tasks import import_errors, tasks

    rows = [{"id": tid, "instruction": cls.instruction} for tid, cls in tasks().items()]
    if as_json:
        typer.echo(json.dumps(rows, indent=2))
        return
    width = max((len(r["id"]) for r in rows), default=0)
    for r in rows:
        typer.echo(f"{r['id']:<{width}}  {r['instruction']}")
    for module, error in import_errors().items():
        typer.echo(f"warning: task module {module!r} failed to import: {error}", err=True)


@sim_app.command()
def capture(
    task: str = typer.Argument(..., help="Task id (see `sim list`)."),
    seed: int = typer.Option(0, "--seed", help="Scene seed."),
    out: Path = typer.Option(..., "--out", help="Run directory to write observation/ and sim/ into."),
    elevation: float = typer.Option(45.0, "--elevation", help="Third-person camera elevation, 0..90 deg."),
    azimuth: float = typer.Option(0.0, "--azimuth", help="Camera azimuth (deg); +-20 deg jitter per seed on top."),
    size: str = typer.Option("640x480", "--size", help="Image size WIDTHxHEIGHT (at least 64x64)."),
    depth_noise: str = typer.Option("realsense", "--depth-noise",
                                    help="Sensor model: none (exact render), realsense (D435-class), heavy."),
    wrist: str = typer.Option("look", "--wrist", help="look: the hand turns so that the wrist camera sees the "
                              "workspace; home: the arm stays at home (its wrist camera sees the table)."),
) -> None:
    """Write RUN/observation/ and the privileged RUN/sim/ (ground truth, scene, masks, meshes)."""
    _check_task(task)
    _check_elevation(elevation)
    image_size = _size(size)
    from omnimanip_cli.sim.capture import capture as do_capture
    from omnimanip_cli.sim.depth_noise import NOISE_LEVELS

    if depth_noise not in NOISE_LEVELS:
        raise _bad_input(f"depth noise: {depth_noise!r} is not one of {', '.join(NOISE_LEVELS)}")
    from omnimanip_cli.sim.capture import check_wrist

    try:
        check_wrist(wrist)
    except SimConfigError as e:
        raise _bad_input(str(e)) from None
    result = do_capture(task, seed, out, elevation=elevation, azimuth=azimuth, image_size=image_size,
                        depth_noise=depth_noise, wrist=wrist)
    typer.echo(f"captured {task} seed {seed} into {result.run_dir} ({len(result.files)} files, "
               f"depth noise {depth_noise})")


@sim_app.command()
def render(
    task: str = typer.Argument(..., help="Task id (see `sim list`)."),
    seed: int = typer.Option(0, "--seed", help="Scene seed."),
    out: Path = typer.Option(..., "--out", help="PNG file to write."),
    elevation: float = typer.Option(45.0, "--elevation", help="Third-person camera elevation, 0..90 deg."),
    azimuth: float = typer.Option(0.0, "--azimuth", help="Camera azimuth (deg)."),
    size: str = typer.Option("640x480", "--size", help="Image size WIDTHxHEIGHT."),
    camera: str = typer.Option("third_person", "--camera", help="third_person or wrist."),
) -> None:
    """Render one camera of the seeded scene to a PNG."""
    _check_task(task)
    _check_elevation(elevation)
    image_size = _size(size)
    if camera not in ("third_person", "wrist"):
        raise _bad_input(f"camera: {camera!r} is not one of third_person, wrist")
    from omnimanip_cli.artifacts.io import write_png_atomic
    from omnimanip_cli.sim.environment import SimEnvironment

    env = SimEnvironment(task, elevation=elevation, azimuth=azimuth, image_size=image_size, cameras=(camera,))
    env.build(seed)
    write_png_atomic(out, env.rig.rgb(env.data, camera))
    env.close()
    typer.echo(f"wrote {out}")


@sim_app.command()
def oracle(
    task: str = typer.Argument(..., help="Task id (see `sim list`)."),
    trials: int = typer.Option(10, "--trials", min=1, help="Number of seeds."),
    seed_start: int = typer.Option(0, "--seed-start", help="First seed."),
    json_out: Path | None = typer.Option(None, "--json", help="Write {task, trials, success_rate} here."),
    verbose: bool = typer.Option(False, "-v", "--verbose", help="Print each trial's diagnostics."),
) -> None:
    """Run the privileged scripted policy over seeds; print each outcome and the success rate."""
    _check_task(task)
    from omnimanip_cli.sim.oracle import oracle_report, run_oracle

    def show(r) -> None:  # type: ignore[no-untyped-def]
        line = f"seed {r.seed}: {'success' if r.success else 'failure'} ({r.seconds:.1f} s)"
        if r.error:
            line += f"  {r.error}"
        if verbose:
            line += f"  {json.dumps(r.diagnostics)}"
        typer.echo(line)

    results = run_oracle(task, range(seed_start, seed_start + trials), on_trial=show)
    report = oracle_report(task, results)
    typer.echo(f"{task}: {sum(r.success for r in results)}/{len(results)} success rate {report['success_rate']:.2f}")
    if json_out is not None:
        from omnimanip_cli.artifacts.io import write_json_atomic

        write_json_atomic(json_out, report)


@sim_app.command()
def bench(
    task: str = typer.Option("pick_cup_on_dish", "--task", help="Task to time."),
    trials: int = typer.Option(10, "--trials", min=1, help="Oracle seeds to time."),
    json_out: Path | None = typer.Option(None, "--json", help="Write the numbers here."),
) -> None:
    """Physics real-time factor (no rendering), one 640x480 RGB-D capture, oracle time over seeds."""
    _check_task(task)
    from omnimanip_cli.sim.bench import run_bench

    numbers = run_bench(task, trials)
    cap = numbers["rgbd_capture_640x480_seconds"]
    typer.echo(f"physics real-time factor (Panda + scene, no rendering): {numbers['physics_real_time_factor']:.1f}x")
    typer.echo(f"RGB-D capture 640x480, one camera: {cap['warm'] * 1000:.0f} ms warm, "
               f"{cap['first'] * 1000:.0f} ms first")
    typer.echo(f"oracle {task} x {trials} seeds: {numbers['oracle_seconds']:.1f} s, "
               f"success rate {numbers['oracle_success_rate']:.2f}")
    if json_out is not None:
        from omnimanip_cli.artifacts.io import write_json_atomic

        write_json_atomic(json_out, numbers)
