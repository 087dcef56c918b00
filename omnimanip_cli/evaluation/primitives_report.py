"""Tables of ``eval primitives``: one row per task and an overall row, printed (rich) or as Markdown."""

from __future__ import annotations

from typing import Any

from omnimanip_cli.evaluation.seeds import seed_text


def _fmt(value: Any, pattern: str) -> str:
    return "-" if value is None else pattern.format(value)


def _cell(stat: dict[str, Any] | None, pattern: str) -> str:
    """'median / p90 (failures)'."""
    s = stat or {}
    cell = f"{_fmt(s.get('median'), pattern)} / {_fmt(s.get('p90'), pattern)}"
    return cell + (f" ({s['failures']})" if s.get("failures") else "")


def _share(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.0f}%"


def title(result: dict[str, Any]) -> str:
    over = result.get("overrides") or []
    return (f"primitives{' + rrc' if result.get('rrc') else ''}, elevation {result['elevation']:g} deg, "
            f"{result['image_size'][0]}x{result['image_size'][1]}, depth noise {result['depth_noise']}, "
            f"wrist camera at {result.get('wrist', 'home')}, seeds "
            f"{seed_text(result['seeds'])} ({result['seed_set']})" + (f", {' '.join(over)}" if over else ""))


def table(result: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """Column titles and rows (per task, then overall)."""
    rrc = bool(result.get("rrc"))
    heads = ["task", "captures", "stages", "failed", "point err cm", "points <= 3 cm", "dir top-1", "axis err deg",
             "axis <= 10", "sense", "plan correct", "primitives s (max)"]
    if rrc:
        heads += ["RRC iters", "RRC s / stage"]
    rows = []
    for name, s in [*result["per_task"].items(), ("overall", result["overall"])]:
        prim = s.get("primitives_s") or {}
        row = [name, str(s["captures"]), str(s["stages"]), str(s["failures"]), _cell(s["point_err_cm"], "{:.2f}"),
               _share(s["points_within_tol"]), _share(s["direction_top1"]),
               _cell(s["axis_err_deg"], "{:.1f}") if s["articulated"] else "",
               _share(s["axis_within_10deg"]) if s["articulated"] else "",
               _share(s["sense_right"]) if s["articulated"] else "", _share(s["plan_correct"]),
               f"{_fmt(prim.get('median'), '{:.2f}')} ({_fmt(prim.get('max'), '{:.2f}')})"]
        if rrc:
            row += [_cell(s["rrc_iterations"], "{:.1f}"), _cell(s["rrc_s"], "{:.2f}")]
        rows.append(row)
    return heads, rows


def print_table(result: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    heads, rows = table(result)
    t = Table(title=title(result) + "; cells: median / p90 (failed)")
    for h in heads:
        t.add_column(h, justify="left" if h == "task" else "right", no_wrap=True)
    for row in rows:
        t.add_row(*row, style="bold" if row[0] == "overall" else None)
    Console(width=220).print(t)


def markdown(result: dict[str, Any], command: str) -> str:
    heads, rows = table(result)
    lines = [f"`{command}`", "", f"{title(result)}; cells: median / p90 (failed)", "",
             "| " + " | ".join(heads) + " |", "|" + "|".join("---" if h == "task" else "---:" for h in heads) + "|"]
    lines += ["| " + " | ".join(f"**{c}**" if r[0] == "overall" and c else c for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"
