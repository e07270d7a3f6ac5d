"""``primacy report``: learning curves, paper-style tables, rliable aggregates and one HTML page.

Output directory::

    curves/<task>-return.{png,svg}     eval return, mean and 95% CI over seeds, one line per setting
    curves/panels-return.{png,svg}     the same, one panel per task in a row (two or more tasks)
    curves/<task>-controller.{png,svg} a controller training (runs of stages): stage score against stages
    curves/<task>-<error>.{png,svg}    MMSE / VME (recent, uniform, reserved) where logged
    tables.md, tables.tex              final performance mean (lo, hi), best bolded, paper's cell beside
    aggregates.md                      IQM / median / mean (stratified bootstrap CIs), P(improvement)
    summary.json                       every number above
    index.html                         all of it in one self-contained page

Definitions of final performance and the CIs: :mod:`primacy.report.stats`.
"""

from __future__ import annotations

import itertools
import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from primacy.drivers.sweep.sweepdir import DEFAULT_SCORE_LAST
from primacy.report.figures import compute_figure, curve_figure, panel_figure, settings_by_task
from primacy.report.load import RunData, load_runs
from primacy.report.paper import human_normalised, paper_aggregate, paper_cell, paper_note, utd_axes
from primacy.report.refit_table import plasticity_lines
from primacy.report.secondary import secondary_lines
from primacy.report.stats import (
    FEW_SEEDS,
    RESAMPLES,
    aggregate,
    bootstrap_ci,
    final_score,
    minimum_detectable_effect,
    pair_fraction,
    paired_test,
    probability_of_improvement,
)
from primacy.report.tables import Cell, Table, to_latex, to_markdown
from primacy.run.score import Report

__all__ = ["write_report"]

ERROR_COLUMNS = {
    "model_mmse_recent": "MMSE (recent D_env)", "model_mmse_uniform": "MMSE (uniform D_env)",
    "model_mmse_reserved": "MMSE (reserved buffer)", "model_vme_recent": "VME (recent D_env)",
    "model_vme_uniform": "VME (uniform D_env)", "model_vme_reserved": "VME (reserved buffer)",
}  # fmt: skip


SPREAD = (f"with {FEW_SEEDS} or more seeds its 95% percentile bootstrap CI, with fewer each seed's value and "
          "their range [min–max]; n seeds")


def _paper_table(runs: list[RunData]) -> str | None:
    """``"9"`` for runs of the ``table9`` (or ``table9-smoke``) sweep preset."""
    m = re.fullmatch(r"table(\d+)(-smoke)?", runs[0].preset) if runs and runs[0].preset else None
    return m.group(1) if m else None


def _rule_text(k: int) -> str:
    return "the last evaluation" if k == 1 else f"the mean of the last {k} evaluations"


def scoring_rule(runs: list[RunData], last: int | None) -> tuple[dict[str, int], str]:
    """Each run's scoring rule (evaluations averaged into its score, by run name) and a sentence that says
    which and where it comes from: ``last`` when given (``--last``), else the rule its sweep preset
    declares (``score_last``), else the default of the mean of the last 5."""
    if last is not None:
        return {r.name: last for r in runs}, f"{_rule_text(last)} of each run (--last {last})"
    ks = {r.name: r.score_last or DEFAULT_SCORE_LAST for r in runs}
    by_rule: dict[tuple[int, str], None] = {}
    for r in runs:
        by_rule[ks[r.name], r.preset if r.score_last else ""] = None
    parts = [f"{_rule_text(k)} of each run ({f'the scoring rule of sweep preset {p}' if p else 'the default'})"
             for k, p in by_rule]
    return ks, "; ".join(parts)


Seeds = dict[str, dict[str, list[int]]]  # setting → task → its runs' seeds, in the order of their scores


def _final_table(runs: list[RunData], ks: dict[str, int], rule: str, resamples: int
                 ) -> tuple[Table, dict[str, dict[str, list[float]]], Seeds]:
    by_task = settings_by_task(runs)
    tasks = list(by_task)
    paper = _paper_table(runs)
    rows: dict[str, dict[str, Cell]] = {}
    finals: dict[str, dict[str, list[float]]] = {}
    seeds: Seeds = {}
    for task, settings in by_task.items():
        for label, group in settings.items():
            scores = [final_score(r.col("eval_return")[np.isfinite(r.col("eval_return"))], ks[r.name]) for r in group]
            finals.setdefault(label, {})[task] = scores
            seeds.setdefault(label, {})[task] = [r.seed for r in group]
            mean, lo, hi = bootstrap_ci(scores, resamples)
            cell = paper_cell(paper, task, group[0].match) if paper else None
            rows.setdefault(label, {})[task] = Cell(mean, lo, hi, len(scores), cell, values=tuple(scores))
    title = f"Final performance: {rule}, mean over seeds ({SPREAD})"
    if not all(r.finished for r in runs):
        title += "; PARTIAL: unfinished runs included as they stand"
    if paper:
        title += f"; beside it the paper's Table {paper} (MuJoCo -v2, 5 seeds)"
    table = Table(title, tasks, rows)
    table.mark_best()
    return table, finals, seeds


BY_BEST = "scores divided by the best setting's mean score on each task"


def _normalised(finals: dict[str, dict[str, list[float]]]) -> tuple[dict[str, np.ndarray], str, bool]:
    """setting → ``[runs, tasks]`` scores for aggregation: human-normalised on Atari, raw returns on DMC
    (0-1000, as the paper aggregates them), else divided by the best setting's mean on each task. The flag
    says whether the scores are raw returns."""
    tasks = sorted({t for per in finals.values() for t in per})
    atari = all(human_normalised(t, 0.0) is not None for t in tasks)
    dmc = all(t.startswith("dmc/") for t in tasks)
    best = {t: max(np.mean(per[t]) for per in finals.values() if t in per) for t in tasks}
    out = {}
    for label, per in finals.items():
        if set(per) != set(tasks):
            continue  # aggregates need every task
        n = min(len(per[t]) for t in tasks)
        cols = []
        for t in tasks:
            s = np.asarray(per[t][:n], dtype=float)
            if atari:
                s = np.array([human_normalised(t, x) for x in s])
            elif not dmc:
                s = s / (abs(best[t]) or 1.0)
            cols.append(s)
        out[label] = np.stack(cols, axis=1)
    how = ("human-normalised scores ((score - random) / (human - random))" if atari else
           "raw DMC returns (0-1000)" if dmc else BY_BEST)
    return out, how, dmc and not atari


def _best_label(labels: list[str], rest: dict[str, str], axis: str) -> str:
    """A row of the best-over-UTD table: the settings' own labels with their differing part joined, e.g.
    ``A 1×/10× dUTD + reset (best per task)`` from ``A 1× dUTD + reset`` and ``A 10× dUTD + reset``; settings
    without display labels keep the ``key=value`` form."""
    words = [x.split(" ") for x in labels]
    if len(labels) > 1 and "=" not in "".join(labels):
        head = len(os.path.commonprefix(words))
        tail = len(os.path.commonprefix([w[head:][::-1] for w in words]))
        middles = [" ".join(w[head: len(w) - tail]) for w in words]
        if all(middles):
            parts = [*words[0][:head], "/".join(middles), *words[0][len(words[0]) - tail:]]
            return " ".join(parts) + " (best per task)"
    key = " ".join([rest.get("group", "")] + [f"{k}={v}" for k, v in rest.items() if k != "group"]).strip()
    return f"{key} (best {axis})"


def _best_over_utd(finals: dict[str, dict[str, list[float]]], matches: dict[str, dict[str, str]]
                   ) -> tuple[dict[str, dict[str, list[float]]], dict[str, dict[str, str]]]:
    """The paper's DMC-table view: per setting without its model-UTD value, on each task the scores of the
    ratio with the best mean. Empty when the settings do not vary a model-UTD axis (:func:`utd_axes`)."""
    axis = next((a for a in utd_axes() if all(a in matches.get(label, {}) for label in finals)), None)
    if axis is None or len({matches[label][axis] for label in finals}) < 2:
        return {}, {}
    out: dict[str, dict[str, list[float]]] = {}
    keys: dict[str, dict[str, str]] = {}
    best_mean: dict[tuple[str, str], float] = {}
    siblings: dict[str, list[str]] = {}
    for label in finals:
        rest = {k: v for k, v in matches[label].items() if k != axis}
        siblings.setdefault(json.dumps(rest, sort_keys=True), []).append(label)
    for label, per in finals.items():
        rest = {k: v for k, v in matches[label].items() if k != axis}
        key = _best_label(siblings[json.dumps(rest, sort_keys=True)], rest, axis)
        keys[key] = rest
        for task, scores in per.items():
            m = float(np.mean(scores))
            if m > best_mean.get((key, task), -np.inf):
                best_mean[key, task] = m
                out.setdefault(key, {})[task] = scores
    return out, keys


def _intervals(scores: dict[str, np.ndarray]) -> str:
    """What the aggregate table's intervals are: rliable's stratified bootstrap from FEW_SEEDS runs a task on,
    none below (a bootstrap over fewer runs is no 95% interval; ``report/stats.py``)."""
    n = min(len(s) for s in scores.values())
    return "stratified bootstrap 95% CIs" if n >= FEW_SEEDS else f"n = {n} runs a task: no intervals below {FEW_SEEDS}"


def _aggregate_lines(scores: dict[str, np.ndarray], resamples: int, raw: bool, paper: dict[str, dict] | None
                     ) -> tuple[list[str], dict[str, Any]]:
    agg = aggregate(scores, resamples=min(resamples, 2_000))
    few = min(len(s) for s in scores.values()) < FEW_SEEDS  # runs a task: a bootstrap over them is no 95% CI
    fmt = ("{:.0f}" if raw else "{:.3f}") if few else "{:.0f} ({:.0f}, {:.0f})" if raw else "{:.3f} ({:.3f}, {:.3f})"
    head = "| setting | IQM | Median | Mean |" + (" paper IQM | paper Median | paper Mean |" if paper else "")
    lines = [head, "|---|---|---|---|" + ("---|---|---|" if paper else "")]
    for label, m in agg.items():
        row = f"| {label} | " + " | ".join(fmt.format(p, lo, hi) for p, lo, hi in m.values()) + " |"
        if paper:
            cell = paper.get(label)
            row += (" " + " | ".join("{:.0f} ({:.0f}, {:.0f})".format(*cell[k]) for k in ("iqm", "median", "mean"))
                    + " |") if cell else " | | |"
        lines.append(row)
    return lines, agg


def _aggregates(finals: dict[str, dict[str, list[float]]], resamples: int, matches: dict[str, dict[str, str]],
                preset: str) -> tuple[str, dict[str, Any]]:
    scores, how, raw = _normalised(finals)
    if not scores or (len(scores) < 2 and how == BY_BEST):
        return "", {}  # one setting divided by its own mean is 1 everywhere: nothing to aggregate
    per_utd = {label: paper_aggregate(preset, "per_utd", matches.get(label, {})) for label in scores}
    per_utd = {k: v for k, v in per_utd.items() if v}
    lines = [f"**Aggregates over tasks** ({how}; rliable, {_intervals(scores)})", ""]
    if per_utd:
        lines[0] += "; beside it the paper's " + _paper_name(next(iter(per_utd.values())))
    rows, agg = _aggregate_lines(scores, resamples, raw, per_utd or None)
    lines += rows
    labels = list(scores)
    pairs = list(itertools.combinations(labels, 2)) if len(labels) <= 6 else [(labels[0], x) for x in labels[1:]]
    poi = {}
    if pairs:
        lines += ["", "**Probability of improvement** P(X > Y)", "", "| X | Y | P(X > Y) |", "|---|---|---|"]
        for x, y in pairs:
            p, lo, hi = probability_of_improvement(scores[x], scores[y], resamples=min(resamples, 2_000))
            poi[f"{x} > {y}"] = (p, lo, hi)
            n = min(len(scores[x]), len(scores[y]))  # runs per task
            interval = f" ({lo:.3f}, {hi:.3f})" if n >= FEW_SEEDS else f" (n = {n} runs a task: no interval)"
            lines.append(f"| {x} | {y} | {p:.3f}{interval} |")
    out = {"normalisation": how, "aggregates": agg, "probability_of_improvement": poi}
    best, keys = _best_over_utd(finals, matches)
    best_scores, _, _ = _normalised(best) if best else ({}, "", False)
    if best_scores:
        paper = {label: paper_aggregate(preset, "best_utd", keys[label]) for label in best_scores}
        paper = {k: v for k, v in paper.items() if v}
        beside = "; beside it the paper's " + _paper_name(next(iter(paper.values()))) if paper else ""
        lines += ["", "**Best over model UTD ratios** (on each task the ratio with the best mean, as the paper's "
                  f"DMC table reports; {_intervals(best_scores)}){beside}", ""]
        rows, best_agg = _aggregate_lines(best_scores, resamples, raw, paper or None)
        lines += rows
        out["aggregates_best_over_utd"] = best_agg
    if per_utd or best_scores:
        note = paper_note(preset)
        if note:
            lines += ["", note]
    return "\n".join(lines) + "\n", out


def _paper_name(cell: dict[str, Any]) -> str:
    return "DMC table (main text)" if cell["table"] == "dmc" else f"Table {cell['table']}"


def figure_parts(settings: dict[str, list[RunData]], plan: dict[str, Any] | None
                 ) -> list[tuple[str, dict[str, list[RunData]]]]:
    """The settings of one task split into one figure per sweep group (a file suffix ``-group`` each; one part,
    no suffix, where the sweep has one group). A group's figure also draws each setting that the plan compares
    one of the group's settings against (``compare``'s Y of an X in the group), after the group's own: a
    variant is read beside its baseline in the same axes."""
    groups: dict[str, dict[str, list[RunData]]] = {}
    for label, runs in settings.items():
        groups.setdefault(runs[0].match.get("group", ""), {})[label] = runs
    if len(groups) == 1:
        return [("", settings)]
    pairs = _planned_pairs(plan, list(settings)) or []
    parts = []
    for group, part in groups.items():
        partners = [y for x, y in pairs if x in part and y not in part]
        parts.append((f"-{group}", {**part, **{y: settings[y] for y in dict.fromkeys(partners)}}))
    return parts


def _model_only_figures(model_only: list[RunData], out: Path) -> list[tuple[str, Path]]:
    """The error curves of runs of the world model alone (log scale), one figure per task and column (and per
    sweep group, where a sweep has several: a figure per training rule, not ten lines in one, with the baselines
    the plan compares the group's settings against: :func:`figure_parts`), and one figure of every setting
    against the model's gradient steps."""
    figures = []
    plan = next((r.plan for r in model_only if r.plan), None)
    for task, settings in settings_by_task(model_only).items():
        score = next(iter(settings.values()))[0].score
        parts = figure_parts(settings, plan)
        for col, name in score.drawn():  # as the registry entry declares them
            for suffix, part in parts:
                stem = out / "curves" / f"{task.replace('/', '_')}-{col[6:]}{suffix}"
                for p in curve_figure(task, part, col, name, stem, log_y=score.log_scale, xlabel=score.x_label):
                    if p.suffix == ".png":
                        figures.append((f"{task}: {name}{suffix.replace('-', ', ')}", p))
        col, name = score.drawn()[0]
        stem = out / "curves" / f"{task.replace('/', '_')}-{col[6:]}-by-compute"
        for p in compute_figure(task, settings, col, name, stem, log_y=score.log_scale):
            if p.suffix == ".png":
                figures.append((f"{task}: {name}, against the model's gradient steps", p))
    return figures


def _figures(runs: list[RunData], trainings: list[RunData], model_only: list[RunData], out: Path
             ) -> list[tuple[str, Path]]:
    """Every figure of the report (PNG paths, titled): controller trainings, the multi-task panels,
    then per task its return and model-error curves."""
    figures: list[tuple[str, Path]] = []
    for task, settings in settings_by_task(trainings).items():
        score = next(iter(settings.values()))[0].score
        for p in curve_figure(task, settings, score.column, score.label, out / "curves" /
                              f"{task.replace('/', '_')}-controller", xlabel=score.x_label):
            if p.suffix == ".png":
                figures.append((f"{task}: controller training", p))
    figures += _model_only_figures(model_only, out)
    for p in panel_figure(settings_by_task(runs), "eval_return", "eval return", out / "curves" / "panels-return"):
        if p.suffix == ".png":
            figures.append(("all tasks: return", p))
    for task, settings in settings_by_task(runs).items():
        safe = task.replace("/", "_")
        for p in curve_figure(task, settings, "eval_return", "eval return", out / "curves" / f"{safe}-return"):
            if p.suffix == ".png":
                figures.append((f"{task}: return", p))
        for col, name in ERROR_COLUMNS.items():
            for p in curve_figure(task, settings, col, name, out / "curves" / f"{safe}-{col[6:]}", log_y=True):
                if p.suffix == ".png":
                    figures.append((f"{task}: {name}", p))
    return figures


def write_report(paths: list[str | Path], out: str | Path, last: int | None = None, resamples: int = RESAMPLES,
                 partial: bool = False) -> Path:
    """Write the report of the runs under ``paths`` to ``out``; returns the path of ``index.html``.

    Only finished runs count unless ``partial`` (then unfinished ones are included as they are). A run's
    score is the mean of its last ``last`` evaluations, by default the rule its sweep preset declares
    (:func:`scoring_rule`).
    """
    from primacy.report.html import write_html

    if (last is not None and last < 1) or resamples < 1:
        raise ValueError(f"--last and --resamples must be >= 1, got {last} and {resamples}")
    runs = load_runs(paths, partial=partial)
    if not runs:
        what = "runs with metrics" if partial else "finished runs (done.json; --partial includes unfinished ones)"
        raise ValueError(f"no {what} in " + ", ".join(map(str, paths)))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # each run is reported as its algorithm's registry entry declares (Algorithm.score): returns, a model
    # error (the world model alone), or curves only (controller trainings)
    trainings = [r for r in runs if r.score.report is Report.curves]
    model_only = [r for r in runs if r.score.report is Report.errors]
    runs = [r for r in runs if r.score.report is Report.returns]
    if model_only and not runs:
        return _model_only_report(model_only, trainings, out, last, resamples)
    if not runs:
        raise ValueError("only controller trainings found: a report needs runs with evaluation returns")
    figures = _figures(runs, trainings, model_only, out)
    ks, rule = scoring_rule(runs, last)
    table, finals, seeds = _final_table(runs, ks, rule, resamples)
    md, tex = to_markdown(table), to_latex(table)
    try:
        matches = {r.setting: r.match for r in runs}
        plan = next((r.plan for r in runs if r.plan), None)
        one_task = len({t for per in finals.values() for t in per}) == 1
        # a plan on one task: its paired table is the comparison; scores divided by the best setting's on that one
        # task repeat the table above, and P(X > Y) over every pair would test what the plan did not fix
        agg_md, agg = ("", {}) if plan and one_task else _aggregates(finals, resamples, matches,
                                                                      runs[0].preset or "")
        paired = paired_lines(finals, seeds, table.tasks, pairs=_planned_pairs(plan, list(finals)))
        agg_md = (plan_lines(plan, runs[0].preset) + paired + "\n" if paired else "") + agg_md
    except ImportError:
        agg_md, agg = "Aggregates need rliable and scipy: pip install 'primacy[report]'\n", {}
    if model_only:  # runs of the world model alone beside runs with returns (a recorded stream's own run)
        error_table, error_md, _, agg["model_only"] = _model_only_tables(model_only, last, resamples)
        md, tex = md + "\n" + to_markdown(error_table), tex + "\n" + to_latex(error_table)
        agg_md += "\n" + error_md
    (out / "tables.md").write_text(md)
    (out / "tables.tex").write_text(tex)
    (out / "aggregates.md").write_text(agg_md)
    summary = {
        "definitions": {"final_performance": f"eval_return: {rule}",
                        "ci": f"95% percentile bootstrap over seeds, {resamples} resamples, seed 0"},
        "runs": [{"name": r.name, "setting": r.setting, "task": r.task, "seed": r.seed, "dir": str(r.run_dir)}
                 for r in runs],
        "final": {label: {t: {"scores": s, "mean": table.rows[label][t].mean, "lo": table.rows[label][t].lo,
                              "hi": table.rows[label][t].hi, "paper": table.rows[label][t].paper}
                          for t, s in per.items()} for label, per in finals.items()},
        **agg,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    return write_html(out / "index.html", runs + model_only, figures, md, agg_md, rule, resamples)


def _planned_pairs(plan: dict[str, Any] | None, labels: list[str]) -> list[tuple[str, str]] | None:
    """The plan's pairs as the report's labels name them (a label may carry its sweep's overlay suffix);
    ``None`` without a plan: every pair."""
    if not plan:
        return None

    def find(label: str) -> str | None:
        return next((k for k in labels if k == label or k.startswith(label + " (overlay=")), None)

    pairs = [(find(x), find(y)) for x, y in plan.get("compare", [])]
    return [(x, y) for x, y in pairs if x is not None and y is not None]


def plan_lines(plan: dict[str, Any] | None, preset: str) -> str:
    """The plan a sweep preset fixed before its runs (``plan:``), as the report prints it above the tests."""
    if not plan:
        return ""
    return (f"**Plan** (sweep preset {preset}, fixed before the runs). Score: {plan['score']} Test: {plan['test']} "
            f"Power: {plan['power']}\n\n")


def paired_lines(finals: dict[str, dict[str, list[float]]], seeds: dict[str, dict[str, list[int]]],
                 tasks: list[str], fmt: str = ".0f", lower: bool = False,
                 pairs: list[tuple[str, str]] | None = None) -> str:
    """The pairs of settings (``pairs``: as a sweep's plan lists them; ``None``: every pair) on each task,
    compared on the seeds both ran: the paired difference X − Y with its t interval and p values
    (:func:`~primacy.report.stats.paired_test`), the smallest difference a paired t test over those pairs
    detects with 80% power at 5% given their spread, and the share of run pairs in which X is better, with its
    n and no interval (``report/stats.py``: why)."""
    better = "lower" if lower else "higher"
    lines = [f"**Paired comparisons** (X − Y over the seeds both ran; detectable: the smallest true difference a "
             f"paired t test over these pairs detects with 80% power at 5%, from their spread; P(X better) the "
             f"share of run pairs in which X is {better})", "",
             "| task | X | Y | X − Y | detectable | P(X better) |", "|---|---|---|---|---|---|"]
    for task in tasks:
        labels = [label for label in finals if task in finals[label]]
        chosen = itertools.combinations(labels, 2) if pairs is None else [
            (x, y) for x, y in pairs if x in labels and y in labels]
        for x, y in chosen:
            sx = dict(zip(seeds[x][task], finals[x][task], strict=True))
            sy = dict(zip(seeds[y][task], finals[y][task], strict=True))
            common = sorted(sx.keys() & sy.keys())
            test = paired_test([sx[s] for s in common], [sy[s] for s in common]) if common else None
            diff = test.text(fmt) if test else "no common seeds"
            sd = float(np.std([sx[s] - sy[s] for s in common], ddof=1)) if len(common) > 1 else float("nan")
            mde = minimum_detectable_effect(sd, len(common)) if len(common) > 1 else float("inf")
            detectable = f"{mde:{fmt}}" if np.isfinite(mde) else "n/a"
            a, b = (finals[y][task], finals[x][task]) if lower else (finals[x][task], finals[y][task])
            share = f"{pair_fraction(a, b):.2f} ({len(finals[x][task])} × {len(finals[y][task])} runs)"
            lines.append(f"| {task} | {x} | {y} | {diff} | {detectable} | {share} |")
    return "\n".join(lines) + "\n" if len(lines) > 4 else ""  # no pair: no table


def _model_only_tables(model_only: list[RunData], last: int | None, resamples: int
                       ) -> tuple[Table, str, str, dict[str, Any]]:
    """The final error on the next window of the stream of runs of the world model alone: its table, the
    P(X < Y) lines, the scoring rule and the summary's entries."""
    ks, rule = scoring_rule(model_only, last)
    rule = rule.replace("evaluations", "rows")
    score = model_only[0].score
    rows: dict[str, dict[str, Cell]] = {}
    finals: dict[str, dict[str, list[float]]] = {}
    seeds: Seeds = {}
    by_task = settings_by_task(model_only)
    for task, settings in by_task.items():
        for label, group in settings.items():
            scores = [final_score(r.col(score.column)[np.isfinite(r.col(score.column))], ks[r.name])
                      for r in group]
            finals.setdefault(label, {})[task] = scores
            seeds.setdefault(label, {})[task] = [r.seed for r in group]
            mean, lo, hi = bootstrap_ci(scores, resamples)
            rows.setdefault(label, {})[task] = Cell(mean, lo, hi, len(scores), fmt=".3g", values=tuple(scores))
    table = Table(f"Final {score.label} ({score.better} is better): {rule}, mean over seeds ({SPREAD})",
                  list(by_task), rows)
    table.mark_best(lowest=not score.higher_is_better)
    try:
        plan = next((r.plan for r in model_only if r.plan), None)
        agg_md = plan_lines(plan, model_only[0].preset) + paired_lines(
            finals, seeds, list(by_task), fmt=".3g", lower=not score.higher_is_better,
            pairs=_planned_pairs(plan, list(finals)))
        pairs = _planned_pairs(plan, list(finals))
        secondary = secondary_lines(model_only, score.secondary, ks,
                                    pairs if pairs is not None else list(itertools.combinations(finals, 2)))
        agg_md += ("\n" if agg_md and secondary else "") + secondary
        agg_md += ("\n" if agg_md else "") + plasticity_lines(model_only, pairs)
    except ImportError:
        agg_md = "Paired comparisons need scipy: pip install 'primacy[report]'\n"
    summary = {"definitions": {"final": f"{score.column}: {rule}"},
               "runs": [{"name": r.name, "setting": r.setting, "task": r.task, "seed": r.seed, "dir": str(r.run_dir)}
                        for r in model_only],
               "final": {label: {t: {"scores": sc, "mean": rows[label][t].mean, "lo": rows[label][t].lo,
                                     "hi": rows[label][t].hi} for t, sc in per.items()}
                         for label, per in finals.items()}}
    return table, agg_md, rule, summary


def _model_only_report(model_only: list[RunData], trainings: list[RunData], out: Path, last: int | None, resamples: int
                       ) -> Path:
    """The report of runs of the world model alone: error curves, and a table of the final error on the next
    window of their stream."""
    from primacy.report.html import write_html

    figures = _figures([], trainings, model_only, out)
    table, agg_md, rule, summary = _model_only_tables(model_only, last, resamples)
    md, tex = to_markdown(table), to_latex(table)
    (out / "tables.md").write_text(md)
    (out / "tables.tex").write_text(tex)
    (out / "aggregates.md").write_text(agg_md)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    score = model_only[0].score
    return write_html(out / "index.html", model_only, figures, md, agg_md, rule, resamples,
                      measure=f"{score.label} ({score.better} is better)")
