"""What a run is judged by: the score its algorithm's registry entry declares (``Algorithm.score``).

The generic infrastructure (the learning-curve PNG of ``run/plot.py``, the report) reads the
score from the entry instead of guessing it from which metrics a run happens to log.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

__all__ = ["RETURN", "Report", "Score"]


class Report(str, Enum):
    """Which part of a report tables a run's score."""

    returns = "returns"  # evaluation returns: final-performance tables, aggregates, the paper's numbers
    errors = "errors"  # a model error (lower is better): its own table and P(X < Y) lines
    curves = "curves"  # curves only (a controller training's stage scores)


@dataclass(frozen=True)
class Score:
    """A run's score: a ``metrics.csv`` column (``{column}_std``, when logged, its spread) and how to read it.

    Attributes:
        column: the column scored.
        higher_is_better: its direction.
        label: the y-axis label of its curve.
        x_label: what ``env_step`` counts in its curve.
        spread: what ``{column}_std`` is (the band's legend).
        log_scale: draw it on a log axis (errors spanning decades).
        report: the part of a report that tables it.
        curves: the ``(column, title)`` curves a report draws for it (the score's own first); empty: the
            score alone.
        secondary: other ``(column, title)`` errors a report compares on the score's pairs and rows, labelled
            as not the score (``report/secondary.py``).
    """

    column: str = "eval_return"
    higher_is_better: bool = True
    label: str = "return"
    x_label: str = "env steps"
    spread: str = "± std over episodes"
    log_scale: bool = False
    report: Report = Report.returns
    curves: tuple[tuple[str, str], ...] = ()
    secondary: tuple[tuple[str, str], ...] = ()

    @property
    def better(self) -> str:
        """``"higher"`` or ``"lower"``: which way the score improves, as reports print it."""
        return "higher" if self.higher_is_better else "lower"

    def drawn(self) -> tuple[tuple[str, str], ...]:
        """The curves a report draws: :attr:`curves`, else the score itself."""
        return self.curves or ((self.column, self.label),)

    def columns(self) -> dict[str, str]:
        """column → title of every column this score knows: its own, its curves and its secondary errors."""
        return {self.column: self.label, **dict(self.curves), **dict(self.secondary)}

    def scored_by(self, column: str) -> Score:
        """The same score read on another of its :meth:`columns` (a sweep plan's ``column``): that column first
        among the curves, the score's own column among the secondary errors. A column it does not know leaves
        it as it is: a sweep's runs that act keep their return where the plan scores another error of others."""
        if not column or column == self.column or column not in self.columns():
            return self
        known = self.columns()
        title = dict(self.secondary).get(column) or known[column]
        own = (self.column, dict(self.curves).get(self.column, self.label))
        curves = tuple(c for c in self.curves if c[0] == column) + tuple(c for c in self.curves if c[0] != column)
        secondary = (own, *(c for c in self.secondary if c[0] != column))
        return replace(self, column=column, label=title, curves=curves, secondary=secondary)


RETURN = Score()
"""The deterministic policy's evaluation return: what an algorithm that acts is judged by."""
