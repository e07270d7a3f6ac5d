"""A learning-curve PNG of one run: its score (its algorithm's ``Algorithm.score``, by default the
evaluation return) against env steps, resets marked."""

from __future__ import annotations

from pathlib import Path

from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir
from primacy.run.score import RETURN, Score

__all__ = ["plot_learning_curve"]


def plot_learning_curve(run_dir: str | Path, score: Score = RETURN, out: str | Path | None = None) -> Path:
    """Write ``learning_curve.png`` (or ``out``) for ``run_dir``, drawing ``score``; returns its path."""
    from matplotlib.figure import Figure  # not pyplot: no global figure state, and faster to import

    run_dir = Path(run_dir)
    rows = read_metrics(run_dir / RunDir.METRICS)
    out = Path(out) if out else run_dir / RunDir.CURVE
    y = score.column
    every = rows
    rows = [r for r in rows if r.get(y)]  # rows without the score (before a first training) are left out
    steps = [int(float(r["env_step"])) for r in rows]
    ret = [float(r[y]) for r in rows]
    std = [float(r.get(f"{y}_std") or 0) for r in rows]
    fig = Figure(figsize=(6, 3.6), dpi=120)
    ax = fig.subplots()
    if score.log_scale:
        ax.set_yscale("log")
    ax.plot(steps, ret, color="C0", lw=1.6, label=y.replace("_", " "))
    lo = [m - s for m, s in zip(ret, std, strict=True)]
    hi = [m + s for m, s in zip(ret, std, strict=True)]
    ax.fill_between(steps, lo, hi, color="C0", alpha=0.2, lw=0, label=score.spread)
    resets = [int(float(r["env_step"])) for r in every if r.get("reset_events")]
    for i, s in enumerate(resets):
        ax.axvline(s, color="C3", ls="--", lw=0.8, label="reset" if i == 0 else None)
    ax.set_xlabel(score.x_label)
    ax.set_ylabel(score.label)
    ax.set_title(run_dir.name, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out)
    return out
