"""Schedules of a run, all in one phase convention: the run's one clock vocabulary.

**Convention.** ``step`` is the number of loop steps taken so far (1 after the first step,
warm-up included, as the paper's budgets count); a loop step is an env step, or an agent
step (``action_repeat`` env steps) for an algorithm that repeats its actions. An event is
checked right after that step.

- :class:`Periodic` fires at ``first`` and then every ``every`` steps after it; ``every == 0``
  never fires (model trainings, evaluations, checkpoints).
- :class:`ResetSchedule` says when every algorithm resets: every ``interval`` units of
  :class:`ResetUnit`, aligned to the multiples of the interval (Algorithm 1's
  ``step % I_r == 0``), from a first step on, never at the run's last step.
- :class:`Ratio` is an update rate, ``utd_mult`` updates per ``every`` steps: the base rate
  ``1 / every`` times the UTD multiplier (the paper's model UTD, Sec. 4 and Appendix C.1).
- :class:`Linear` is a schedule of a value, a function of an index the algorithm chooses
  (e.g. the epoch ``step // epoch_length``).

The counting schedules are stateless. :meth:`ResetSchedule.count` and :meth:`Ratio.count`
give the events due by a step; a loop that runs ``count(step) - done`` events keeps ``done``
in its checkpointed counters, so a resumed run decides exactly as an uninterrupted one.

Each algorithm builds its own schedules from its config, in its own package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

__all__ = ["Linear", "Periodic", "Ratio", "ResetSchedule", "ResetUnit", "aligned"]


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


class ResetUnit(str, Enum):
    """What a reset interval counts (``reset.unit``)."""

    env_steps = "env_steps"  # simulator steps: agent steps × action repeat (DMC's step counts)
    frames = "frames"  # the same count, named as Atari counts it (agent steps × frame skip)
    agent_steps = "agent_steps"  # policy decisions

    def per_step(self, action_repeat: int) -> int:
        """Units in one agent step."""
        return 1 if self is ResetUnit.agent_steps else action_repeat


@dataclass(frozen=True)
class ResetSchedule:
    """When a run resets: once per ``interval`` units of a count that grows ``factor`` units per step.

    A reset is due at the first step at or past each multiple of ``interval`` (counted in
    units from 0), from step ``start`` on; multiples passed before ``start`` are dropped. With
    ``factor == 1`` that is Algorithm 1's ``step % I_r == 0`` at steps ``>= start``.

    Attributes:
        interval: units between resets; 0 never resets.
        factor: units per loop step (``ResetUnit.per_step(action_repeat)`` where actions repeat; else 1).
        start: the first step that may reset (e.g. the first learning step).
        last: the run's last step, where a reset would be used by nothing, so none fires there, in
            every algorithm (e.g. 2e5 frames fire once in Atari 100k; a run of 600 steps with a
            reset every 300 resets once).
    """

    interval: int
    last: int
    factor: int = 1
    start: int = 1

    def count(self, step: int) -> int:
        """Resets due by ``step`` (the last-step rule aside): multiples of ``interval`` passed from ``start`` on."""
        if self.interval <= 0 or step < self.start:
            return 0
        return step * self.factor // self.interval - (self.start - 1) * self.factor // self.interval

    def __call__(self, step: int, done: int | None = None) -> bool:
        """Whether to reset right after ``step``.

        Args:
            step: the loop step just taken.
            done: resets done so far, from the run's checkpointed counters (a reset the last-step
                rule withheld is then made up at the next step of a run resumed past it);
                ``None``: the resets due by ``step - 1``, the stateless rule.
        """
        if step >= self.last:
            return False
        return self.count(step) > (self.count(step - 1) if done is None else done)


@dataclass(frozen=True)
class Ratio:
    """An update rate: ``mult`` updates per ``every`` steps, i.e. ``utd_mult`` times the base rate ``1 / every``.

    ``utd_mult`` means the same in every algorithm (a multiplier of the base update rate); two
    modes turn the rate into steps, each the algorithm's own and kept exactly:

    - :attr:`period` (e.g. a model training every ``model.train_every`` steps): one update every
      ``max(1, round(every / mult))`` steps, so each training fits the model at evenly spaced steps.
    - :meth:`count` (e.g. a world model trained every ``train_every`` agent steps):
      ``floor(steps · mult / every)`` updates by ``steps`` steps, fractions carrying over (2× at
      ``every = 1`` gives two updates per step).

    Attributes:
        every: steps per update at 1× (the algorithm's ``train_every``).
        mult: the UTD multiplier (> 0).
    """

    every: int
    mult: float = 1.0

    @property
    def period(self) -> int:
        """Steps between updates, rounded to a whole number of steps (at least 1)."""
        return max(1, round(self.every / self.mult))

    def count(self, steps: int) -> int:
        """Updates due after ``steps`` steps (0 before any), fractions carried over."""
        return math.floor(steps * self.mult / self.every) if steps > 0 else 0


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
