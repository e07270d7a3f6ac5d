"""The secondary errors of runs of the world model alone: the paired comparisons of the score's pairs on the
other errors the runs log (the paper's sampled MMSE, Appendix A; the error on D_env itself, Fig. 7).

They are read with the score's own rule (its last rows) and the same pairs, but they are not the plan's score:
the table says so, and no correction is made for testing several errors on the same runs.
"""

from __future__ import annotations

import numpy as np

from primacy.report.load import RunData
from primacy.report.stats import final_score, paired_test, small_p

__all__ = ["secondary_lines"]


def _finals(runs: list[RunData], column: str, ks: dict[str, int]) -> dict[str, dict[str, dict[int, float]]]:
    """setting → task → seed → the run's score on ``column`` (its last ``ks[run]`` finite rows); runs that
    never logged the column are left out."""
    out: dict[str, dict[str, dict[int, float]]] = {}
    for r in runs:
        values = r.col(column)
        values = values[np.isfinite(values)]
        if values.size:
            out.setdefault(r.setting, {}).setdefault(r.task, {})[r.seed] = final_score(values, ks[r.name])
    return out


def _cell(x: dict[int, float], y: dict[int, float], fmt: str) -> str:
    common = sorted(x.keys() & y.keys())
    if not common:
        return "–"
    t = paired_test([x[s] for s in common], [y[s] for s in common])
    if t.n < 2:
        return f"{t.mean:+{fmt}} (n = 1)"
    return f"{t.mean:+{fmt}} ({t.lo:+{fmt}}, {t.hi:+{fmt}}), n = {t.n}, p = {t.p_t:.2f} / {small_p(t.p_exact)}"


def secondary_lines(runs: list[RunData], columns: tuple[tuple[str, str], ...], ks: dict[str, int],
                    pairs: list[tuple[str, str]], fmt: str = ".3g") -> str:
    """One table: for each pair X, Y of the score's comparisons, the paired difference X − Y on each of
    ``columns`` (``(column, title)``) that the runs log, with its Student-t 95% interval, n and the t test's and
    the exact sign-flip test's p. Empty when no column is logged or no pair is given."""
    finals = {column: _finals(runs, column, ks) for column, _ in columns}
    shown = [(column, title) for column, title in columns if finals[column]]
    if not shown or not pairs:
        return ""
    tasks = sorted({r.task for r in runs})
    head = " | ".join(f"{title}: X − Y" for _, title in shown)
    lines = ["**Secondary errors** (not the plan's score: the same pairs and rows, X − Y over the seeds both ran "
             "with its t 95% interval, n and p (t test / exact sign-flip); several errors tested on the same runs, "
             "no correction for it)", "", f"| task | X | Y | {head} |", "|---|---|---|" + "---|" * len(shown)]
    for task in tasks:
        for x, y in pairs:
            cells = [_cell(finals[c][x][task], finals[c][y][task], fmt)
                     if task in finals[c].get(x, {}) and task in finals[c].get(y, {}) else "–" for c, _ in shown]
            if any(c != "–" for c in cells):
                lines.append(f"| {task} | {x} | {y} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n" if len(lines) > 4 else ""
