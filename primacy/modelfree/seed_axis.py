"""SAC alone for several seeds in one process: ``primacy train sac seeds=0,1,2,3,4`` (issue 12).

Each seed is a :class:`~primacy.modelfree.loop.SACAlone` of its own (shell, run directory, env,
D_env, generators, counters and its one-agent SAC); :class:`~primacy.agents.seed_axis.AgentSeedAxis`
acts and learns for all of them at once. Agent resets draw each seed's fresh weights with its own
generator, as a single run does.
"""

from __future__ import annotations

from typing import Any

from primacy.agents.seed_axis import AgentSeedAxis
from primacy.modelfree.config import SACRunConfig
from primacy.modelfree.loop import SACAlone
from primacy.run.rundir import RunDir
from primacy.run.seed_group import build_members, start_shells
from primacy.run.shell import end_steps

__all__ = ["SACSeedAxis"]


class SACSeedAxis:
    """S seeds of one SAC-alone config in one process (see the module docstring).

    Args:
        cfgs: one config per seed, equal but for ``seed`` and ``run.dir``.
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's checkpoint when resuming (all at one env step), else ``None``.
    """

    def __init__(self, cfgs: list[SACRunConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        self.cfg = cfgs[0]
        self.runs = build_members(SACAlone, cfgs, run_dirs, checkpoints)
        self.shells = [r.shell for r in self.runs]
        self.learners = [r.learner for r in self.runs]
        self.agents = AgentSeedAxis(self.learners, self.cfg)

    @property
    def shell(self) -> Any:
        return self.shells[0]

    def start(self) -> None:
        """Start every seed's shell (restoring it on resume), then stack the seeds' agents."""
        start_shells(self.shells)
        self.agents.stack()

    def train(self) -> None:
        """Every seed, from the shells' env step to ``total_steps`` (the loop of ``modelfree/loop.py``)."""
        first, utd, agents = self.runs[0], self.cfg.agent.utd, self.agents
        evaluate = [r.evaluate for r in self.runs]
        while self.shell.step < self.cfg.total_steps:
            metrics = agents.env_steps(self.shell.step)
            step = self.shell.step
            if step >= first.learning_starts:
                metrics = [m | u for m, u in zip(metrics, agents.update(utd), strict=True)]
            if first.reset_due(step):
                metrics = [m | r for m, r in zip(metrics, agents.reset_agents(), strict=True)]
            end_steps(self.shells, metrics, evaluate, before_io=agents.copy_out)
        agents.copy_out()
        for learner in self.learners:
            learner.finish()
