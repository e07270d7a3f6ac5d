"""MBPO's schedule hook: how a plug-in (e.g. a learned hyper-controller) moves three of its settings.

MBPO knows nothing of any plug-in; a plug-in implements :class:`SchedulePlugin` and is handed to
:class:`~primacy.mbpo.loop.MBPO` by whoever builds the run (the registry, ``algos.py``).

**When it is called.** At every env step ``t`` for which :meth:`ScheduleHook.due` is true, right
after the model training of ``t`` (if one was due) and before the rollouts and agent updates of
``t`` (Algorithm 1's order in ``mbpo/loop.py``), so a decision sees the newest holdout loss and
acts on this step's rollouts and updates.

**What it may read.** The run given to :meth:`SchedulePlugin.build` and to
:meth:`ScheduleHook.decide`: ``run.cfg``, ``run.learner.agent`` (SAC), ``run.learner.env_buffer``
(D_env), ``run.mixer`` (it may draw batches with its own generator), ``run.shell.latest`` (the
newest metrics) and the metrics of step ``t`` so far. It must not draw from the run's generators.

**What it may set.** Only :attr:`ScheduleHook.knobs`: the real-data ratio of the agent's batches,
the agent UTD (SAC updates per env step) and the rollout length k. MBPO reads them at every
rollout and agent update; nothing else of the run is the hook's to change.

**What it adds to the run.** Its declared metrics (columns of ``metrics.csv``), one checkpoint
part under its ``name`` (its ``state_dict``), and :meth:`ScheduleHook.after_save`, called after
every checkpoint (e.g. a log file beside it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from primacy.run.metrics import Metric

__all__ = ["Knobs", "ScheduleHook", "SchedulePlugin"]


@dataclass(frozen=True)
class Knobs:
    """The MBPO settings a schedule hook moves."""

    real_ratio: float = 0.05
    agent_utd: int = 20
    rollout_length: int = 1


class ScheduleHook(Protocol):
    """One run's schedule (see the module docstring)."""

    knobs: Knobs

    def due(self, step: int) -> bool: ...

    def decide(self, step: int, run: Any, metrics: dict[str, Any]) -> dict[str, Any]:
        """Decide at env step ``step``; returns the decision's metrics (declared by the plug-in)."""
        ...

    def after_save(self) -> None: ...

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...


class SchedulePlugin(Protocol):
    """What builds a run's :class:`ScheduleHook` and what it adds to the run."""

    @property
    def name(self) -> str:
        """Its checkpoint part."""
        ...

    @property
    def metrics(self) -> Sequence[Metric]:
        """The columns its decisions add to ``metrics.csv``."""
        ...

    def build(self, run: Any) -> ScheduleHook:
        """The hook of the MBPO run ``run`` (its parts are built; its shell is not started)."""
        ...
