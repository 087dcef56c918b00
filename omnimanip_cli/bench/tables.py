"""The report's tables, computed from trial records alone (so ``bench report DIR`` rebuilds them).

A table is a dict ``{"id", "title", "note", "columns", "rows"}`` of strings; markdown rendering is in
``report.py``. Records are grouped by their setting (ablation, elevation, depth noise, displacement, image
size, the user's config); a table varies one dimension and holds the others fixed:

- Table 1 (the paper's): per task and the rigid and articulated totals, one column group per ablation, with
  the paper's closed-loop and open-loop numbers beside ``none`` and ``open_loop_planning`` and the differences;
- Table 2: per elevation (viewpoint sweep), with the paper's recycle_battery rows;
- Table 3: success and RRC iterations per direction sampling strategy, with the paper's two tasks;
- sweeps over depth noise and displacement; ablation deltas; planning and execution seconds; failures.

Only ``done`` records count; ``not_applicable`` ones are listed; lost ones live apart in report.json.
"""

from __future__ import annotations

import functools
import re
import statistics
from collections.abc import Callable, Iterable
from dataclasses import dataclass, fields
from typing import Any

from omnimanip_cli.bench import paper
from omnimanip_cli.bench.trials import ARTICULATED, PLANNING, RIGID, TrialResult, summarise

Table = dict[str, Any]
DIMENSIONS = ("ablation", "elevation", "depth_noise", "perturb_cm", "image_size", "base_hash", "wrist")
GROUPS = (("rigid", RIGID), ("articulated", ARTICULATED))
_RESULT_FIELDS = {f.name for f in fields(TrialResult)}


@dataclass(frozen=True)
class Setting:
    ablation: str
    elevation: float
    depth_noise: str
    perturb_cm: float
    image_size: tuple[int, ...]
    base_hash: str
    wrist: str = "look"

    def without(self, dim: str) -> tuple[Any, ...]:
        return tuple(getattr(self, d) for d in DIMENSIONS if d != dim)


def setting_of(record: dict[str, Any]) -> Setting:
    return Setting(record.get("ablation", "none"), float(record.get("elevation", 45.0)),
                   record.get("depth_noise", "realsense"), float(record.get("perturb_cm", 0.0)),
                   tuple(record.get("image_size") or ()), record.get("base_hash", ""),
                   record.get("wrist", "home"))  # trials recorded before the wrist look had the arm at home


def counted(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in records if r.get("status", "done") == "done"]


def as_result(record: dict[str, Any]) -> TrialResult:
    return TrialResult(**{k: v for k, v in record.items() if k in _RESULT_FIELDS})


def task_order(records: Iterable[dict[str, Any]]) -> list[str]:
    present = {r["task"] for r in records}
    known = [t for t in (*RIGID, *ARTICULATED) if t in present]
    return known + sorted(present - set(known))


# ---------------------------------------------------------------- cells


def pct(k: int, n: int) -> float | None:
    return 100.0 * k / n if n else None


def frac(k: int, n: int) -> str:
    return f"{k}/{n}" if n else "-"


def rate_cell(k: int, n: int) -> str:
    return f"{k}/{n} ({100.0 * k / n:.1f}%)" if n else "-"


def delta(ours: float | None, ref: float | None) -> str:
    if ours is None or ref is None:
        return "-"
    return f"{ours - ref:+.1f}"


def successes(records: list[dict[str, Any]]) -> tuple[int, int]:
    return sum(bool(r.get("success")) for r in records), len(records)


def _rows_with_totals(tasks: list[str], cells: Callable[[list[str], bool], list[str]]) -> list[list[str]]:
    """Task rows, then each group's total after its tasks (as the paper lays Table 1 out), then overall."""
    rows: list[list[str]] = []
    for group, members in GROUPS:
        mine = [t for t in tasks if t in members]
        if not mine:
            continue
        rows.extend([f"`{t}`", *cells([t], False)] for t in mine)
        rows.append([f"**{group} total**", *cells(mine, True)])
    others = [t for t in tasks if t not in RIGID and t not in ARTICULATED]
    rows.extend([f"`{t}`", *cells([t], False)] for t in others)
    if len(tasks) > 1:
        rows.append(["**overall**", *cells(tasks, True)])
    return rows


def _by_setting(records: list[dict[str, Any]]) -> dict[Setting, list[dict[str, Any]]]:
    out: dict[Setting, list[dict[str, Any]]] = {}
    for r in records:
        out.setdefault(setting_of(r), []).append(r)
    return out


def families(records: list[dict[str, Any]], dim: str) -> dict[tuple[Any, ...], dict[Any, list[dict[str, Any]]]]:
    """Records grouped by every dimension but ``dim``, then by their value of ``dim``."""
    out: dict[tuple[Any, ...], dict[Any, list[dict[str, Any]]]] = {}
    for s, rs in _by_setting(records).items():
        out.setdefault(s.without(dim), {}).setdefault(getattr(s, dim), []).extend(rs)
    return out


def paired(family: dict[Any, list[dict[str, Any]]]) -> tuple[dict[Any, list[dict[str, Any]]], int]:
    """Each column restricted to the (task, seed) pairs every column has (a comparison on the same trials),
    and how many trials that leaves out; unchanged when the columns share none."""
    keys = [{(r["task"], r["seed"]) for r in rs} for rs in family.values()]
    common = set.intersection(*keys) if keys else set()
    if not common:
        return family, 0
    out = {v: [r for r in rs if (r["task"], r["seed"]) in common] for v, rs in family.items()}
    return out, sum(len(rs) for rs in family.values()) - sum(len(rs) for rs in out.values())


def _left_out(n: int) -> str:
    return f" {n} trials outside the tasks and seeds that every column shares are left out here." if n else ""


def _fixed(dim: str, key: tuple[Any, ...], multi_base: bool) -> str:
    names = [d for d in DIMENSIONS if d != dim]
    parts = []
    for name, value in zip(names, key):
        if name == "image_size":
            parts.append("x".join(str(v) for v in value))
        elif name == "base_hash":
            if multi_base:
                parts.append(f"config {value[:8]}")
        elif name == "perturb_cm":
            parts.append(f"displacement {value:g} cm" if value else "no displacement")
        elif name == "elevation":
            parts.append(f"elevation {value:g} deg")
        elif name == "depth_noise":
            parts.append(f"depth noise {value}")
        elif name == "wrist":
            parts.append(f"wrist camera at {value}")
        else:
            parts.append(f"ablation {value}")
    return ", ".join(parts)


DEFAULT_SETTING = {"ablation": "none", "elevation": 45.0, "depth_noise": "realsense", "perturb_cm": 0.0}


def is_default(key: tuple[Any, ...], dim: str = "ablation") -> bool:
    """Whether a family (the key of ``families(records, dim)``) holds the paper's Table 1 setting otherwise:
    45 degrees, realsense depth noise, nothing displaced, no ablation."""
    fixed = dict(zip([d for d in DIMENSIONS if d != dim], key))
    return all(fixed[d] == v for d, v in DEFAULT_SETTING.items() if d in fixed)


def _multi_base(records: list[dict[str, Any]]) -> bool:
    return len({r.get("base_hash", "") for r in records}) > 1


# ---------------------------------------------------------------- Table 1


def _table1_cells(by_ablation: dict[str, list[dict[str, Any]]], ablations: list[str], ts: list[str],
                  total: bool) -> list[str]:
    out = []
    base = successes([r for r in by_ablation.get("none", []) if r["task"] in ts])
    for a in ablations:
        k, n = successes([r for r in by_ablation[a] if r["task"] in ts])
        out.append(rate_cell(k, n) if total else frac(k, n))
        if a in paper.TABLE1_COLUMNS:
            ref = paper.TABLE1_COLUMNS[a][1]
            known = [t for t in ts if t in ref]
            pk, pn = sum(ref[t] for t in known), paper.TRIALS * len(known)
            out.append(rate_cell(pk, pn) if total else frac(pk, pn))
            out.append(delta(pct(k, n), pct(pk, pn)))
        elif "none" in by_ablation:
            out.append(delta(pct(k, n), pct(*base)))
    return out


def table1(records: list[dict[str, Any]]) -> list[Table]:
    records = counted(records)
    multi = _multi_base(records)
    tables = []
    fams = families(records, "ablation")
    default = {k for k in fams if is_default(k)}
    chosen = {k for k, f in fams.items() if len(f) >= 2} | default
    if not chosen and fams:
        chosen = {max(fams, key=lambda k: sum(len(v) for v in fams[k].values()))}
    for key, family in fams.items():
        if key not in chosen:
            continue
        by_ablation, left = paired(family)
        ablations = sorted(by_ablation, key=lambda a: (a != "none", a != "open_loop_planning", a))
        tasks = task_order(r for rs in by_ablation.values() for r in rs)
        columns = ["task"]
        for a in ablations:
            columns.append(f"ours: {a}")
            if a in paper.TABLE1_COLUMNS:
                name = paper.TABLE1_COLUMNS[a][0]
                columns += [f"paper: {name}", f"vs paper {name} (points)"]
            elif "none" in by_ablation:
                columns.append("vs ours none (points)")

        cells = functools.partial(_table1_cells, by_ablation, ablations)
        tables.append({"id": "table1", "title": f"Table 1: success per task ({_fixed('ablation', key, multi)})",
                       "note": "The paper's numbers are real-robot trials (10 per task, GPT-4o); ours are simulated "
                               "trials; totals are over the tasks shown; differences are ours minus the reference, "
                               "in percentage points." + _left_out(left),
                       "columns": columns, "rows": _rows_with_totals(tasks, cells)})
    return tables


# ---------------------------------------------------------------- sweeps (Table 2 and the others)


def sweep_table(records: list[dict[str, Any]], dim: str, title: str, fmt: Callable[[Any], str],
                wanted: Callable[[list[Any]], bool] = lambda values: len(values) >= 2) -> list[Table]:
    records = counted(records)
    multi = _multi_base(records)
    tables = []
    for key, family in families(records, dim).items():
        by_value, left = paired(family)
        values = sorted(by_value, key=sort_key(dim))
        if not wanted(values):
            continue
        tasks = task_order(r for rs in by_value.values() for r in rs)

        cells = functools.partial(_sweep_cells, by_value, values)
        rows = _rows_with_totals(tasks, cells)
        if dim == "elevation":
            for method, per_elevation in paper.TABLE2.items():
                row = [f"paper {method} (`{paper.TABLE2_TASK}`)"]
                rates = [100.0 * per_elevation[v] / paper.TRIALS for v in values if v in per_elevation]
                row += [frac(per_elevation[v], paper.TRIALS) if v in per_elevation else "-" for v in values]
                row.append(f"{max(rates) - min(rates):.1f}" if rates else "-")
                rows.append(row)
        tables.append({"id": f"sweep_{dim}", "title": f"{title} ({_fixed(dim, key, multi)})",
                       "note": "spread: best minus worst success rate across the columns, percentage points."
                               + _left_out(left),
                       "columns": ["task", *[fmt(v) for v in values], "spread (points)"], "rows": rows})
    return tables


def sort_key(dim: str) -> Callable[[Any], Any]:
    if dim == "depth_noise":
        order = {"none": 0, "realsense": 1, "heavy": 2}
        return lambda v: (order.get(v, 9), str(v))
    return lambda v: v


def _sweep_cells(by_value: dict[Any, list[dict[str, Any]]], values: list[Any], ts: list[str],
                 total: bool) -> list[str]:
    rates = []
    out = []
    for v in values:
        k, n = successes([r for r in by_value[v] if r["task"] in ts])
        out.append(rate_cell(k, n) if total else frac(k, n))
        if n:
            rates.append(100.0 * k / n)
    out.append(f"{max(rates) - min(rates):.1f}" if rates else "-")
    return out


def table2(records: list[dict[str, Any]]) -> list[Table]:
    return sweep_table(records, "elevation", "Table 2: success per camera elevation", lambda v: f"{v:g} deg")


def noise_table(records: list[dict[str, Any]]) -> list[Table]:
    return sweep_table(records, "depth_noise", "Sensor noise sweep: success per depth noise", str)


def perturb_table(records: list[dict[str, Any]]) -> list[Table]:
    return sweep_table(records, "perturb_cm", "Mid-episode displacement: success per displacement",
                       lambda v: f"{v:g} cm", wanted=lambda values: any(v > 0 for v in values))


# ---------------------------------------------------------------- Table 3


def iterations(records: list[dict[str, Any]]) -> tuple[float | None, int]:
    """Mean RRC iterations per task stage over the trials whose rrc finished, and how many trials those are."""
    its = [r["rrc_iterations"] for r in records if r.get("rrc_iterations")]
    flat = [i for per_trial in its for i in per_trial]
    return (statistics.fmean(flat) if flat else None), len(its)


def table3(records: list[dict[str, Any]]) -> list[Table]:
    records = counted(records)
    multi = _multi_base(records)
    tables = []
    names = {"none": "principal axes (ours: none)", "uniform_sampling": "uniform (ours: uniform_sampling)"}
    for key, by_ablation in families(records, "ablation").items():
        if "uniform_sampling" not in by_ablation:
            continue
        by_ablation, left = paired({a: by_ablation[a] for a in ("none", "uniform_sampling") if a in by_ablation})
        strategies = list(by_ablation)
        tasks = task_order(r for a in strategies for r in by_ablation[a])
        columns = ["sampling"]
        for t in tasks:
            columns += [f"`{t}` success", f"`{t}` RRC iterations"]
        rows = []
        for a in strategies:
            row = [names[a]]
            for t in tasks:
                rs = [r for r in by_ablation[a] if r["task"] == t]
                k, n = successes(rs)
                it, m = iterations(rs)
                row += [rate_cell(k, n), "-" if it is None else f"{it:.2f} ({m} trials)"]
            rows.append(row)
        for a in strategies:
            row = [f"paper: {'OmniManip' if a == 'none' else 'uniform'}"]
            for t in tasks:
                ref = paper.TABLE3[a].get(t)
                row += ["-", "-"] if ref is None else [f"{100 * ref[0]:.0f}%", f"{ref[1]:.1f}"]
            rows.append(row)
        fixed = _fixed("ablation", key, multi)
        tables.append({"id": "table3", "title": f"Table 3: direction sampling efficiency ({fixed})",
                       "note": "RRC iterations: the mean number of candidates checked per task stage "
                               "(len(iterations) per stage in rrc/rrc.json), over the trials whose rrc finished."
                               + _left_out(left),
                       "columns": columns, "rows": rows})
    return tables


# ---------------------------------------------------------------- deltas, seconds, failures


def ablation_table(records: list[dict[str, Any]]) -> list[Table]:
    records = counted(records)
    multi = _multi_base(records)
    tables = []
    for key, family in families(records, "ablation").items():
        if "none" not in family or len(family) < 2:
            continue
        by_ablation, left = paired(family)
        rows = []
        ref = {g: successes([r for r in by_ablation["none"] if r["task"] in m]) for g, m in GROUPS}
        ref["overall"] = successes(by_ablation["none"])
        for a in sorted(by_ablation, key=lambda a: (a != "none", a)):
            row = [a]
            for g, members in (*GROUPS, ("overall", None)):
                rs = [r for r in by_ablation[a] if members is None or r["task"] in members]
                k, n = successes(rs)
                row += [rate_cell(k, n), "-" if a == "none" else delta(pct(k, n), pct(*ref[g]))]
            rows.append(row)
        tables.append({"id": "ablations", "title": f"Ablations against none ({_fixed('ablation', key, multi)})",
                       "note": "the same tasks and seeds under each ablation; difference: ablation minus none, "
                               "percentage points (the paper: open-loop planning costs 16.6 rigid and 16.7 "
                               "articulated points)." + _left_out(left),
                       "columns": ["ablation", "rigid", "vs none", "articulated", "vs none", "overall", "vs none"],
                       "rows": rows})
    return tables


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.2f}" if values else "-"


def seconds_table(records: list[dict[str, Any]]) -> list[Table]:
    records = counted(records)
    multi = _multi_base(records)
    stages = list(PLANNING)
    rows = []
    for s, rs in _by_setting(records).items():
        results = [as_result(r) for r in rs]
        planned = [r.planning_seconds for r in results if all(st in r.stage_seconds for st in PLANNING)]
        row = [_label(s, multi), str(len(rs)), _median(planned), str(len(planned)),
               _median([r.execution_seconds for r in results if r.execution_seconds > 0])]
        row += [_median([r.stage_seconds[st] for r in results if st in r.stage_seconds]) for st in stages]
        row.append(_median([r["wall_seconds"] for r in rs if r.get("wall_seconds")]))
        rows.append(row)
    return [{"id": "seconds", "title": "Planning and execution seconds (medians)",
             "note": "planning: segment..solve summed, over the trials whose planning stages all ran; "
                     "wall: a whole trial (capture, every stage, bookkeeping) in its worker.",
             "columns": ["setting", "trials", "planning s", "planned trials", "execution s",
                         *[f"{st} s" for st in stages], "wall s"], "rows": rows}] if rows else []


def _reason_kinds(reasons: dict[str, int], chars: int = 150) -> list[tuple[str, int]]:
    """Reasons that differ only in their numbers (118 mm, 109 mm) counted as one, shown by their first example."""
    kinds: dict[str, list[Any]] = {}
    for text, n in reasons.items():
        entry = kinds.setdefault(re.sub(r"\d+(?:\.\d+)?", "#", text), [text, 0, 0])
        entry[1] += n
        entry[2] += 1
    out = [((("e.g. " if variants > 1 else "") + text)[:chars], n) for text, n, variants in kinds.values()]
    return sorted(out, key=lambda kv: -kv[1])


def failure_table(records: list[dict[str, Any]], reasons: int = 3) -> list[Table]:
    multi = _multi_base(records)
    rows = []
    for s, rs in _by_setting(counted(records)).items():
        summary = summarise([as_result(r) for r in rs])
        for stage, f in summary["failures"].items():
            top = _reason_kinds(f["reasons"])[:reasons]
            tasks = sorted({r["task"] for r in rs if not r.get("success") and r.get("failed_stage") == stage})
            rows.append([_label(s, multi), stage, str(f["count"]), ", ".join(f"`{t}`" for t in tasks),
                         "; ".join(f"{text} ({n})" for text, n in top)])
    return [{"id": "failures", "title": "Where the failed trials stopped",
             "note": "every failed trial counts once, at the stage that failed (execute stage N: the task stage "
                     "the execution failed in; crash: an error the pipeline did not turn into a stage failure).",
             "columns": ["setting", "stage", "failures", "tasks", "most frequent reasons"],
             "rows": rows}] if rows else []


def not_counted_table(records: list[dict[str, Any]], lost: list[dict[str, Any]]) -> list[Table]:
    multi = _multi_base([*records, *lost])
    rows = [[_label(setting_of(r), multi), f"`{r['task']}`", str(r["seed"]), r.get("status", ""), r.get("reason", "")]
            for r in [*records, *lost] if r.get("status", "done") != "done"]
    return [{"id": "not_counted", "title": "Trials not counted",
             "note": "not_applicable: the condition cannot act on the task (listed, not counted); lost: the worker "
                     "died twice (rerunning the same command retries them).",
             "columns": ["setting", "task", "seed", "status", "reason"], "rows": rows}] if rows else []


def _label(s: Setting, multi_base: bool) -> str:
    text = f"{s.ablation}, {s.elevation:g} deg, {s.depth_noise}"
    if s.perturb_cm:
        text += f", displacement {s.perturb_cm:g} cm"
    if s.wrist != "look":
        text += f", wrist {s.wrist}"
    if multi_base:
        text += f", config {s.base_hash[:8]}"
    return text


def all_tables(records: list[dict[str, Any]], lost: list[dict[str, Any]] | None = None) -> list[Table]:
    return [*table1(records), *table2(records), *table3(records), *noise_table(records),
            *perturb_table(records), *ablation_table(records), *seconds_table(records),
            *failure_table(records), *not_counted_table(records, lost or [])]
