"""Schedules of a run, all in one phase convention.

**Convention.** ``step`` is the number of env steps taken so far (1 after the first step,
warm-up included, as the paper's budgets count). An event is checked right after that
step. :class:`Periodic` fires at ``first`` and then every ``every`` steps after it;
``every == 0`` never fires. A schedule of a value (:class:`Linear`) is a function of an
index the algorithm chooses (e.g. the epoch ``step // epoch_length``).

Each algorithm builds its own schedules from its config, in its own package.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Linear", "Periodic", "aligned"]


@dataclass(frozen=True)
class Periodic:
    """Fires at ``first``, ``first + every``, ``first + 2·every``, … (never when ``every == 0``)."""

    every: int
    first: int

    def __call__(self, step: int) -> bool:
        return self.every > 0 and step >= self.first and (step - self.first) % self.every == 0


def aligned(every: int, start: int = 1) -> Periodic:
    """Fires at the multiples of ``every`` that are ``>= start`` (Algorithm 1's ``step % I == 0``)."""
    first = -(-max(start, 1) // every) * every if every > 0 else 0
    return Periodic(every, first)


@dataclass(frozen=True)
class Linear:
    """``low`` until index ``start``, then linear to ``high`` at index ``end``, then ``high``; truncated to int.

    The official model-based code's rollout-length schedule ``[start, end, low, high]``.
    """

    start: int
    end: int
    low: float
    high: float

    def __call__(self, index: int) -> int:
        if self.end == self.start:
            frac = 1.0 if index >= self.end else 0.0
        else:
            frac = min(1.0, max(0.0, (index - self.start) / (self.end - self.start)))
        return int(self.low + frac * (self.high - self.low))
