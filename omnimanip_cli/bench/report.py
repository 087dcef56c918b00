"""DIR/report.md and DIR/plots/*.png from the trial records in DIR/report.json (``bench report DIR``).

The markdown holds the tables of ``tables.py`` (the paper's Tables 1-3 and the sweeps, with the paper's
numbers beside ours), the plots, and the commands and seeds the trials came from.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omnimanip_cli.artifacts.io import write_text_atomic
from omnimanip_cli.bench import charts, paper, tables
from omnimanip_cli.bench.store import Ledger
from omnimanip_cli.bench.trials import ARTICULATED, RIGID

REPORT_JSON, REPORT_MD, PLOTS = "report.json", "report.md", "plots"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")  # a reason may hold either


def markdown_table(table: tables.Table) -> str:
    lines = [f"### {table['title']}", "", table["note"], "",
             "| " + " | ".join(map(_cell, table["columns"])) + " |", "|" + "---|" * len(table["columns"])]
    lines += ["| " + " | ".join(map(_cell, row)) + " |" for row in table["rows"]]
    return "\n".join(lines)


def _largest(families: dict[Any, dict[Any, list[dict[str, Any]]]], dim: str, minimum: int = 1,
             ) -> dict[Any, list] | None:
    """The family to plot: most columns, then the paper's default setting, then most trials; paired."""
    best = [k for k, f in families.items() if len(f) >= minimum]
    if not best:
        return None
    key = max(best, key=lambda k: (len(families[k]), tables.is_default(k, dim),
                                   sum(len(v) for v in families[k].values())))
    return tables.paired(families[key])[0]


def _rate(records: list[dict[str, Any]]) -> float | None:
    k, n = tables.successes(records)
    return tables.pct(k, n)


def plot_success_per_task(records: list[dict[str, Any]], path: Path) -> Path | None:
    family = _largest(tables.families(records, "ablation"), "ablation")
    if family is None:
        return None
    tasks = tables.task_order(r for rs in family.values() for r in rs)
    cats = [*tasks, *[g for g, members in tables.GROUPS if any(t in members for t in tasks)]]
    members = dict(tables.GROUPS)

    def subset(rs: list[dict[str, Any]], cat: str) -> list[dict[str, Any]]:
        return [r for r in rs if (r["task"] in members[cat] if cat in members else r["task"] == cat)]

    series = {a: [_rate(subset(family[a], c)) for c in cats]
              for a in sorted(family, key=lambda a: (a != "none", a))}
    ref = []
    for c in cats:
        ts = [t for t in tasks if t in members[c]] if c in members else [c]
        known = [t for t in ts if t in paper.TABLE1_CLOSED_LOOP]
        ref.append(100.0 * sum(paper.TABLE1_CLOSED_LOOP[t] for t in known) / (10 * len(known)) if known else None)
    return charts.bar_chart(path, "Success per task and ablation", cats, series, "success (%)",
                            reference=("paper: closed-loop", ref))


def _sweep_plot(records: list[dict[str, Any]], dim: str, path: Path, title: str, fmt: Any) -> Path | None:
    family = _largest(tables.families(records, dim), dim, minimum=2)
    if family is None:
        return None
    values = sorted(family, key=tables.sort_key(dim))
    tasks = tables.task_order(r for rs in family.values() for r in rs)
    series: dict[str, list[float | None]] = {t: [_rate([r for r in family[v] if r["task"] == t]) for v in values]
                                             for t in tasks}
    if len(tasks) > 1:
        series["all tasks"] = [_rate(family[v]) for v in values]
    dashed: set[str] = set()
    if dim == "elevation":
        for method, per in paper.TABLE2.items():
            name = f"paper {method} ({paper.TABLE2_TASK})"
            series[name] = [100.0 * per[v] / paper.TRIALS if v in per else None for v in values]
            dashed.add(name)
    return charts.line_chart(path, title, [fmt(v) for v in values], series, "success (%)", dashed=frozenset(dashed))


def plot_rrc_iterations(records: list[dict[str, Any]], path: Path) -> Path | None:
    family = _largest(tables.families(records, "ablation"), "ablation")
    if family is None:
        return None
    tasks = tables.task_order(r for rs in family.values() for r in rs)
    series = {a: [tables.iterations([r for r in family[a] if r["task"] == t])[0] for t in tasks]
              for a in sorted(family, key=lambda a: (a != "none", a))}
    if not any(v is not None for vs in series.values() for v in vs):
        return None
    top = max(v for vs in series.values() for v in vs if v is not None)
    return charts.bar_chart(path, "RRC iterations per task stage (mean)", tasks, series, "iterations",
                            ymax=max(2.0, float(int(top) + 1)))


def write_plots(records: list[dict[str, Any]], folder: Path) -> list[Path]:
    records = tables.counted(records)
    made = [plot_success_per_task(records, folder / "success_per_task.png"),
            _sweep_plot(records, "elevation", folder / "success_vs_elevation.png", "Success against camera elevation",
                        lambda v: f"{v:g} deg"),
            _sweep_plot(records, "depth_noise", folder / "success_vs_depth_noise.png", "Success against depth noise",
                        str),
            _sweep_plot(records, "perturb_cm", folder / "success_vs_displacement.png",
                        "Success against mid-episode displacement", lambda v: f"{v:g} cm"),
            plot_rrc_iterations(records, folder / "rrc_iterations.png")]
    return [p for p in made if p is not None]


def _header(ledger: Ledger) -> list[str]:
    records = ledger.records()
    done = tables.counted(records)
    seeds = sorted({r["seed"] for r in records})
    lines = ["# Benchmark report", "",
             f"{len(done)} trials counted ({sum(bool(r.get('success')) for r in done)} successes), "
             f"{len(records) - len(done)} not applicable, {len(ledger.lost)} lost; tasks: "
             f"{', '.join(f'`{t}`' for t in tables.task_order(records)) or '-'}; seeds: "
             f"{_ranges(seeds) or '-'}. Rigid tasks: {', '.join(RIGID)}; articulated: {', '.join(ARTICULATED)}.",
             "", "Commands that produced these trials (in order):", ""]
    for run in ledger.runs:
        lines.append(f"- `{run.get('command', '?')}`: {run.get('ran', 0)} trials run, {run.get('skipped', 0)} "
                     f"skipped as finished, {run.get('seconds', 0):.0f} s wall, executor {run.get('executor', '?')} "
                     f"x{run.get('workers', 1)}, started {run.get('started', '?')}")
    return lines


def _ranges(values: list[int]) -> str:
    out, start = [], None
    for i, v in enumerate(values):
        if start is None:
            start = v
        if i + 1 == len(values) or values[i + 1] != v + 1:
            out.append(f"{start}" if start == v else f"{start}-{v}")
            start = None
    return ", ".join(out)


def write_report(out_dir: Path, ledger: Ledger, *copies: Path) -> dict[str, Any]:
    """Tables into report.json, report.md and the plots; returns what was written."""
    out_dir = Path(out_dir)
    records = ledger.records()
    ledger.tables = tables.all_tables(records, list(ledger.lost.values()))
    plots = write_plots(records, out_dir / PLOTS)
    body = _header(ledger)
    for t in ledger.tables:
        body += ["", markdown_table(t)]
    if plots:
        body += ["", "## Plots", ""]
        body += [f"![{p.stem}]({PLOTS}/{p.name})" for p in plots]
    write_text_atomic(out_dir / REPORT_MD, "\n".join(body) + "\n")
    ledger.save(out_dir / REPORT_JSON, *copies)
    return {"markdown": out_dir / REPORT_MD, "json": out_dir / REPORT_JSON, "plots": plots}
