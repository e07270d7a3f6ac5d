"""The plasticity test's table (``refit.*`` of a world-model run): at each test step, the model trained on since
the start against a fresh one, each trained to early stopping on the same D_env, paired over seeds.

A run that ran the test has a ``refit_step`` column; its row at fed step ``t`` (``refit_step == t``) holds the
test's numbers at ``t``. The table gives, per setting and test step, each model's mean error over seeds and
the paired difference continued − fresh (t interval, t and sign-flip p, :func:`~primacy.report.stats.paired_test`);
a last line per setting pairs each run's mean over its test steps. A positive difference is what a loss of
plasticity predicts: the model trained on since the start cannot reach the fit a new one reaches on the same data.
Under each table, for a sweep plan's pairs (a higher model UTD against a lower), one setting's gap minus the
other's, paired over seeds: positive where the loss grows with the UTD (the paper's premise).
"""

from __future__ import annotations

import numpy as np

from primacy.report.figures import settings_by_task
from primacy.report.load import RunData
from primacy.report.stats import paired_test

__all__ = ["MEASURES", "plasticity_lines", "refit_points"]

MEASURES = {"mse_new": "MSE on the next window", "holdout_mse": "holdout MSE (D_env)"}


def refit_points(run: RunData, measure: str) -> dict[int, tuple[float, float]]:
    """Test step → (continued, fresh) of ``measure`` in ``run`` (empty if it ran no test)."""
    steps, tested = run.col("env_step"), run.col("refit_step")
    continued, fresh = run.col(f"refit_continued_{measure}"), run.col(f"refit_fresh_{measure}")
    if not tested.size or not continued.size:
        return {}
    return {int(s): (float(c), float(f)) for s, t, c, f in zip(steps, tested, continued, fresh, strict=True)
            if np.isfinite(t) and int(s) == int(t)}


def _each(values: list[float]) -> str:
    return f"{np.mean(values):.3g} ({' / '.join(f'{v:.3g}' for v in values)})"


def _gaps(group: list[RunData], measure: str) -> dict[int, float]:
    """Seed → the run's mean of continued − fresh over the test steps every seed of its setting ran."""
    points = {r.seed: refit_points(r, measure) for r in group}
    if not all(points.values()):
        return {}
    steps = sorted(set.intersection(*(set(p) for p in points.values())))
    return {seed: float(np.mean([p[s][0] - p[s][1] for s in steps])) for seed, p in points.items()} if steps else {}


def _growth_lines(runs: list[RunData], measure: str, pairs: list[tuple[str, str]]) -> list[str]:
    """For each pair X, Y (the plan's: a higher model UTD against a lower), X's continued − fresh minus Y's, per
    seed, paired over the seeds both ran: what the premise predicts to be positive (the gap grows with the UTD)."""
    lines = []
    for task, settings in settings_by_task(runs).items():
        for x, y in pairs:
            if x not in settings or y not in settings:
                continue
            gx, gy = _gaps(settings[x], measure), _gaps(settings[y], measure)
            common = sorted(gx.keys() & gy.keys())
            if common:
                diff = paired_test([gx[s] for s in common], [gy[s] for s in common]).text(".3g")
                lines.append(f"| {task} | {x} | {y} | {diff} |")
    if not lines:
        return []
    return ["", "Does the gap grow with the model UTD? X's continued − fresh minus Y's (each run's mean over the test "
            "steps), paired over seeds; a loss of plasticity that grows with the UTD makes it positive.", "",
            "| task | X | Y | X's gap − Y's gap |", "|---|---|---|---|", *lines]


def plasticity_lines(runs: list[RunData], pairs: list[tuple[str, str]] | None = None) -> str:
    """The plasticity test's tables (one per measure), each followed by the growth of its gap over ``pairs``
    (a sweep plan's), or ``""`` when no run ran it."""
    if not any(refit_points(r, "mse_new") for r in runs):
        return ""
    out = []
    for measure, what in MEASURES.items():
        lines = [f"**Plasticity test: {what}** (at each test step, the model trained on since the start "
                 f"(continued) and a fresh one, each trained on the same D_env to early stopping; mean over seeds, "
                 f"each seed's value in brackets; continued − fresh paired over seeds)", "",
                 "| task | setting | fed step | continued | fresh | continued − fresh |", "|---|---|---|---|---|---|"]
        for task, settings in settings_by_task(runs).items():
            for label, group in settings.items():
                points = [refit_points(r, measure) for r in group]
                if not any(points):
                    continue
                steps = sorted(set.intersection(*(set(p) for p in points)))
                for step in steps:
                    c, f = [p[step][0] for p in points], [p[step][1] for p in points]
                    lines.append(f"| {task} | {label} | {step:,} | {_each(c)} | {_each(f)} | "
                                 f"{paired_test(c, f).text('.3g')} |")
                c = [float(np.mean([p[s][0] for s in steps])) for p in points]
                f = [float(np.mean([p[s][1] for s in steps])) for p in points]
                lines.append(f"| {task} | {label} | mean of the {len(steps)} | {_each(c)} | {_each(f)} | "
                             f"{paired_test(c, f).text('.3g')} |")
        lines += _growth_lines(runs, measure, pairs or [])
        out.append("\n".join(lines) + "\n")
    return "\n".join(out)
