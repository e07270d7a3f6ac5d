"""SAC alone for several seeds in one process: ``primacy train sac seeds=0,1,2,3,4`` (issue 12).

Each seed is a :class:`~primacy.modelfree.loop.SACAlone` of its own (shell, run directory,
env, D_env, generators, counters, and a one-agent SAC built as a single run builds it, so
its initial weights are the single run's), and one seed-axis :class:`~primacy.agents.sac.SAC`
(``seeds=S``) does the learning: one batched forward acts for all seeds, and each of the UTD
updates is one batched step on the seeds' own D_env batches (each drawn with its seed's
generator, as a single run draws it). The one-agent SACs are each seed's checkpointed part:
the seed axis copies its state out to them before every evaluation and checkpoint
(:func:`~primacy.agents.seed_states.seed_state`) and stacks them back in on resume.

What differs from S single runs, so results are not bit-identical to them: the policy's
Gaussian noise (acting and in the updates) is drawn for all seeds at once from the process's
torch stream (which every member's checkpoint carries), and batched matmuls round
differently. Agent resets draw each seed's fresh weights with its own generator, as a
single run does.
"""

from __future__ import annotations

from typing import Any

import torch

from primacy.agents.sac import SAC
from primacy.agents.seed_states import seed_state, stacked_state
from primacy.errors import ConfigError
from primacy.modelfree.config import SACRunConfig
from primacy.modelfree.loop import SACAlone
from primacy.run.rundir import RunDir
from primacy.run.shell import end_steps

__all__ = ["SACSeedAxis"]


def _same_but_seed(cfgs: list[SACRunConfig]) -> None:
    def key(c: SACRunConfig) -> Any:
        return {k: v for k, v in vars(c).items() if k not in ("seed", "run")}

    if any(key(c) != key(cfgs[0]) for c in cfgs[1:]):
        raise ConfigError("the seeds of a seed axis must share one config (only seed and run.dir may differ)")


class SACSeedAxis:
    """S seeds of one SAC-alone config in one process (see the module docstring).

    Args:
        cfgs: one config per seed, equal but for ``seed`` and ``run.dir``.
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's checkpoint when resuming (all at one env step), else ``None``.
    """

    def __init__(self, cfgs: list[SACRunConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        _same_but_seed(cfgs)
        self.cfg = cfgs[0]
        self.runs = [SACAlone(c, d, k) for c, d, k in
                     zip(cfgs, run_dirs, checkpoints or [None] * len(cfgs), strict=True)]
        self.shells = [r.shell for r in self.runs]
        self.learners = [r.learner for r in self.runs]
        for s, (run, shell) in enumerate(zip(self.runs, self.shells, strict=True)):
            shell.keep_previous = True
            summary = shell.summary
            shell.summary = lambda row, seed=run.cfg.seed, summary=summary: f"seed {seed} | {summary(row)}"
            if s:
                shell.progress, shell.notes = False, []  # one progress bar and one set of notes
        self.shells[0].notes.append(f"seed axis: seeds {[c.seed for c in cfgs]} in one process")
        one = self.learners[0]
        self.agent = SAC(one.obs_dim, one.act_dim, self.cfg.agent, target_entropy=one.agent.target_entropy,
                         device=self.shells[0].device, seeds=len(cfgs))

    @property
    def shell(self) -> Any:
        return self.shells[0]

    def start(self) -> None:
        """Start every seed's shell (restoring it on resume), then stack the seeds' agents."""
        for shell in self.shells:
            shell.start()
            shell.clock = self.shells[0].clock  # one wall clock for the group
        self.agent.load_state_dict(stacked_state([lr.agent.state_dict() for lr in self.learners]))

    def copy_out(self) -> None:
        """Give each seed's one-agent SAC (its checkpointed, evaluated part) its slice of the seed axis."""
        state = self.agent.state_dict()
        for s, learner in enumerate(self.learners):
            learner.agent.load_state_dict(seed_state(state, s))

    def env_steps(self, step: int) -> list[dict[str, Any]]:
        """One env step of every seed; past the warm-up one batched forward gives all seeds' actions."""
        if not all(lr.behaviour.uses_agent(step) for lr in self.learners):
            return [lr.env_step() for lr in self.learners]
        obs = torch.stack([lr.stepper.tensor(lr.stepper.obs) for lr in self.learners])
        actions = self.agent.act(obs)  # [S, a]
        return [lr.env_step(lambda _, a=actions[s]: a) for s, lr in enumerate(self.learners)]

    def update(self, n: int) -> list[dict[str, Any]]:
        """``n`` batched SAC updates; seed ``s`` learns on its own uniform D_env batches."""
        b = self.cfg.agent.batch_size
        draws = [lr.env_buffer.sample(n * b, lr.gen) for lr in self.learners]
        batch = {k: torch.stack([d[k] for d in draws]).unflatten(1, (n, b)).transpose(0, 1).contiguous()
                 for k in draws[0]}
        for i in range(n):
            out = self.agent.update({k: v[i] for k, v in batch.items()})
        metrics = []
        for s, lr in enumerate(self.learners):
            lr.counters.updates += n
            metrics.append({**{f"sac_{k}": v[s] for k, v in out.items()}, "sac_updates": lr.counters.updates})
        return metrics

    def reset_agents(self) -> list[dict[str, Any]]:
        """Each seed's agent reset, drawn with its own generator as a single run draws it, then stacked back."""
        metrics = [lr.reset_agent() for lr in self.learners]
        self.agent.load_state_dict(stacked_state([lr.agent.state_dict() for lr in self.learners]))
        return metrics

    def train(self) -> None:
        """Every seed, from the shells' env step to ``total_steps`` (the loop of ``modelfree/loop.py``)."""
        first, utd = self.runs[0], self.cfg.agent.utd
        evaluate = [r.evaluate for r in self.runs]
        while self.shell.step < self.cfg.total_steps:
            step = self.shell.step
            metrics = self.env_steps(step)
            if step >= first.learning_starts and utd > 0:
                metrics = [m | u for m, u in zip(metrics, self.update(utd), strict=True)]
            if first.reset_due(step):
                metrics = [m | r for m, r in zip(metrics, self.reset_agents(), strict=True)]
            end_steps(self.shells, metrics, evaluate, before_io=self.copy_out)
        self.copy_out()
        for learner in self.learners:
            learner.finish()
