"""When each part of Algorithm 1 runs, as schedules of the env step (``run/schedule.py``'s convention).

Steps count every env step, warm-up included, as the paper's budgets do.
"""

from __future__ import annotations

from dataclasses import dataclass

from primacy.run.schedule import Periodic, ResetSchedule

__all__ = ["Cadence"]


@dataclass(frozen=True)
class Cadence:
    """The schedules of one MBPO (or SAC-alone) run.

    Attributes:
        warmup: random-action steps; nothing learns before the step after them.
        model: model trainings: at the end of the warm-up, then every ``train_every / utd_mult``.
        rollout: rollout events: with every model training when coupled, else every ``rollout.every``.
        reset: resets at the multiples of ``reset.interval`` once learning has started
            (Algorithm 1: ``step % I_r == 0``), never at the run's last step (nothing would use it).
    """

    warmup: int
    model: Periodic
    rollout: Periodic
    reset: ResetSchedule

    @classmethod
    def build(cls, warmup: int, model_every: int, rollout_every: int, reset_every: int, last: int) -> Cadence:
        """Intervals in env steps (0 = never); ``last``: the run's last step."""
        start = max(warmup, 1)
        return cls(warmup=warmup, model=Periodic(model_every, start), rollout=Periodic(rollout_every, start),
                   reset=ResetSchedule(reset_every, last, start=start))

    def learning(self, step: int) -> bool:
        """Past the warm-up: the model and the agent learn at this step."""
        return step >= max(self.warmup, 1)
