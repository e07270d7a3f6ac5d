"""Report figures: learning curves and model-error curves per task: the mean over seeds, with a 95% bootstrap
band from :data:`~primacy.report.stats.FEW_SEEDS` seeds on and the range of the seeds (min to max) below."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from primacy.report.load import RunData
from primacy.report.stats import FEW_SEEDS, curve_band

__all__ = ["compute_figure", "curve_figure", "panel_figure", "settings_by_task"]


def settings_by_task(runs: list[RunData]) -> dict[str, dict[str, list[RunData]]]:
    """task → setting → its runs (one per seed), in first-seen order."""
    out: dict[str, dict[str, list[RunData]]] = defaultdict(lambda: defaultdict(list))
    for r in runs:
        out[r.task][r.setting].append(r)
    return out


def _aligned(runs: list[RunData], column: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Env steps every seed logged ``column`` at (finite), and the ``[seeds, T]`` values there."""
    per_run = []
    for r in runs:
        x, y = r.col("env_step"), r.col(column)
        ok = np.isfinite(y) & np.isfinite(x) if y.size else np.array([], bool)
        per_run.append(dict(zip(x[ok].astype(int), y[ok], strict=True)))
    common = sorted(set.intersection(*(set(d) for d in per_run))) if per_run else []
    if not common:
        return None
    return np.array(common), np.array([[d[s] for s in common] for d in per_run])


def _draw(ax, settings: dict[str, list[RunData]], column: str) -> int:
    """One line (mean) and band per setting that logged ``column`` (a 95% bootstrap band over seeds, or below
    FEW_SEEDS seeds their range), with a ▼ on the line at each row where its first seed logged a reset (and one
    legend entry for the marks); how many."""
    drawn, marked = 0, False
    for label, runs in settings.items():
        aligned = _aligned(runs, column)
        if aligned is None:
            continue
        steps, values = aligned
        few = len(runs) < FEW_SEEDS
        mean, lo, hi = (values.mean(0), values.min(0), values.max(0)) if few else curve_band(values)
        band = "range" if few else "95% CI"
        (line,) = ax.plot(steps, mean, label=f"{label} (n={len(runs)}, band: {band})", lw=1.6)
        ax.fill_between(steps, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        marks = [s for s in runs[0].resets if steps[0] <= s <= steps[-1]]
        if marks:
            ax.plot(marks, np.interp(marks, steps, mean), "v", color=line.get_color(), ms=4, ls="none")
            marked = True
        drawn += 1
    if marked:
        ax.plot([], [], "v", color="0.35", ms=4, ls="none", label="reset")
    return drawn


def _save(fig, out: Path, rect: tuple[float, float, float, float] = (0, 0, 1, 1)) -> list[Path]:
    import matplotlib.pyplot as plt

    fig.tight_layout(rect=rect)
    out.parent.mkdir(parents=True, exist_ok=True)
    paths = [out.with_suffix(".png"), out.with_suffix(".svg")]
    for p in paths:
        fig.savefig(p)
    plt.close(fig)
    return paths


def curve_figure(task: str, settings: dict[str, list[RunData]], column: str, ylabel: str, out: Path,
                 log_y: bool = False, xlabel: str = "env steps") -> list[Path]:
    """Plot ``column`` against env steps, one line (mean) and band (95% CI) per setting; PNG and SVG.

    Returns the written files ([] when no setting logged ``column``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    if not _draw(ax, settings, column):
        plt.close(fig)
        return []
    if xlabel != "env steps":  # stages, iterations: counts, so whole-number ticks
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    return _finish(fig, ax, task, xlabel, ylabel, log_y, out)


def _finish(fig, ax, task: str, xlabel: str, ylabel: str, log_y: bool, out: Path) -> list[Path]:
    """Title, axis labels, log scale, grid and legend of a one-panel figure; then :func:`_save`."""
    ax.set_title(task)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if log_y:
        ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, frameon=False)
    return _save(fig, out)


def compute_figure(task: str, settings: dict[str, list[RunData]], column: str, ylabel: str, out: Path,
                   x_column: str = "model_updates_total", log_y: bool = False) -> list[Path]:
    """Plot ``column`` against cumulative compute (``x_column``, e.g. the model's gradient steps so far), one
    thin line per run, a colour per setting; PNG and SVG ([] when no run logged both)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    drawn = 0
    for i, (label, runs) in enumerate(settings.items()):
        for j, r in enumerate(runs):
            x, y = r.col(x_column), r.col(column)
            ok = np.isfinite(x) & np.isfinite(y) if x.size and y.size else np.array([], bool)
            if ok.any():
                ax.plot(x[ok], y[ok], color=f"C{i}", lw=0.9, alpha=0.8, label=f"{label} (n={len(runs)})" if j == 0
                        else None)
                drawn += 1
    if not drawn:
        plt.close(fig)
        return []
    return _finish(fig, ax, task, "model gradient steps so far", ylabel, log_y, out)


def panel_figure(by_task: dict[str, dict[str, list[RunData]]], column: str, ylabel: str, out: Path) -> list[Path]:
    """One panel per task in a row (the paper's multi-task figures, e.g. Fig. 15), one legend;
    PNG and SVG. Returns the written files ([] when fewer than two tasks logged ``column``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t, settings in by_task.items() if any(_aligned(r, column) is not None for r in settings.values())]
    if len(tasks) < 2:
        return []
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.4 * len(tasks), 3.3), dpi=120, squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        _draw(ax, by_task[task], column)
        ax.set_title(task, fontsize=9)
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), fontsize=7, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    return _save(fig, out, rect=(0, 0.12, 1, 1))
