"""Declared metrics: every value a run logs has a name and a one-line definition.

An algorithm declares its :class:`Metric` list; ``metrics.csv`` has exactly those columns
in that order, TensorBoard tags come from the names (``model_holdout_mse`` →
``model/holdout_mse``), and logging a name that was not declared raises, so no value
silently vanishes from the files.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

__all__ = ["Metric", "MetricSet", "PerSeed", "UndeclaredMetric", "tag"]


class UndeclaredMetric(KeyError):
    """A value was logged under a name its algorithm did not declare."""


@dataclass(frozen=True)
class Metric:
    """One logged quantity: its column name and what it means."""

    name: str
    doc: str


def tag(name: str) -> str:
    """The TensorBoard tag of a column: the first underscore becomes a slash."""
    head, _, rest = name.partition("_")
    return f"{head}/{rest}" if rest else name


class MetricSet:
    """An ordered set of declared metrics (the ``metrics.csv`` header)."""

    def __init__(self, metrics: Iterable[Metric]):
        self.metrics = list(metrics)
        self.names = [m.name for m in self.metrics]
        dup = {n for n in self.names if self.names.count(n) > 1}
        if dup:
            raise ValueError(f"metrics declared twice: {sorted(dup)}")
        self._known = set(self.names)

    def __contains__(self, name: str) -> bool:
        return name in self._known

    def check(self, names: Iterable[str]) -> None:
        """Raise :class:`UndeclaredMetric` for the first name that is not declared."""
        for n in names:
            if n not in self._known:
                raise UndeclaredMetric(f"metric {n!r} is not declared; declare it with a Metric(name, doc)")

    def doc(self, name: str) -> str:
        return next(m.doc for m in self.metrics if m.name == name)


class PerSeed(list):
    """One metrics dict per seed of a run (a single run: one); ``a | b`` merges them seed by seed, so a
    loop reads ``metrics |= run.train_model()`` whatever the number of seeds."""

    @classmethod
    def empty(cls, seeds: int) -> PerSeed:
        return cls({} for _ in range(seeds))

    def __or__(self, other: list[dict[str, Any]]) -> PerSeed:  # type: ignore[override]
        return PerSeed(a | b for a, b in zip(self, other, strict=True))

    def __ior__(self, other: list[dict[str, Any]]) -> PerSeed:  # type: ignore[override]
        return self | other
