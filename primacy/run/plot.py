"""A learning-curve PNG of one run: evaluation return against env steps, resets marked."""

from __future__ import annotations

from pathlib import Path

from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

__all__ = ["plot_learning_curve"]


def plot_learning_curve(run_dir: str | Path, out: str | Path | None = None) -> Path:
    """Write ``learning_curve.png`` (or ``out``) for ``run_dir``; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    rows = read_metrics(run_dir / RunDir.METRICS)
    out = Path(out) if out else run_dir / RunDir.CURVE
    steps = [int(float(r["env_step"])) for r in rows]
    ret = [float(r["eval_return"]) for r in rows]
    std = [float(r["eval_return_std"] or 0) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=120)
    ax.plot(steps, ret, color="C0", lw=1.6, label="eval return")
    lo = [m - s for m, s in zip(ret, std, strict=True)]
    hi = [m + s for m, s in zip(ret, std, strict=True)]
    ax.fill_between(steps, lo, hi, color="C0", alpha=0.2, lw=0, label="± std over episodes")
    resets = [s for s, r in zip(steps, rows, strict=True) if r.get("reset_events")]
    for i, s in enumerate(resets):
        ax.axvline(s, color="C3", ls="--", lw=0.8, label="reset" if i == 0 else None)
    ax.set_xlabel("env steps")
    ax.set_ylabel("return")
    ax.set_title(run_dir.name, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out
