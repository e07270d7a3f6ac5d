"""SAC alone with a high UTD ratio and agent resets: the model-free baseline (paper Sec. 3, Fig. 2).

One loop for a run of S >= 1 seeds (a single run: one). Per env step, for every seed: act
(random during the warm-up, or a saved policy's with ``init.policy``) and store in D_env; past
the warm-up, ``agent.utd`` SAC updates on D_env batches; when due, reset the whole agent
(Nikishin et al. 2022: actor, critics, targets, temperature and their optimizer states); when
due, evaluate (with the critic's and actor's plasticity
diagnostics) and checkpoint.
"""

from __future__ import annotations

from typing import Any

from primacy.agents.offpolicy import AGENT_METRICS, OffPolicyLearner
from primacy.modelfree.config import SACRunConfig
from primacy.nn.ensemble import precision_note
from primacy.run.rundir import RunDir
from primacy.run.schedule import ResetSchedule
from primacy.run.seeding import init_per_seed, same_but_seed
from primacy.run.shell import end_steps, evaluate_first, group_shells, start_shells

__all__ = ["METRICS", "SACAlone", "train"]

METRICS = AGENT_METRICS


def standard_entropy(env_id: str, act_dim: int) -> float:
    """SAC's standard target entropy −|A| (Haarnoja et al. 2018; the resets paper's SAC), not MBPO's per-env values."""
    return -float(act_dim)


def train(run: SACAlone) -> None:
    """SAC with periodic agent resets for every seed of ``run``, from its env step to ``cfg.total_steps``."""
    cfg = run.cfg
    while run.step < cfg.total_steps:
        metrics, evaluated = run.learner.env_step(), None
        step = run.step
        if step >= run.learning_starts:
            metrics |= run.learner.update(cfg.agent.utd)
        if run.reset_due(step, run.learner.counters[0].resets):
            if cfg.eval.before_reset:  # this step's evaluation measures the agent before the reset (paper's code)
                evaluated = evaluate_first(run.shells, run.evaluate)
            metrics |= run.learner.reset_agent()
        end_steps(run.shells, metrics, run.evaluate, evaluated)
    run.learner.finish()


class SACAlone:
    """A model-free SAC run of ``S`` seeds (a single run: one): their shells and the SAC learner, nothing else.

    Args:
        cfgs: the resolved config of each seed (equal but for ``seed`` and ``run.*``).
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's loaded checkpoint when resuming (restored by :meth:`start`).
    """

    def __init__(self, cfgs: list[SACRunConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        same_but_seed(cfgs)
        self.cfgs, self.cfg = cfgs, cfgs[0]
        cfg = cfgs[0]
        self.shells = shells = group_shells(run_dirs, cfgs, METRICS, cfg.eval.every, checkpoints)
        self.learner = OffPolicyLearner(cfgs, shells, standard_entropy)
        init_per_seed([c.seed for c in cfgs], self.learner.agent.init_seed)
        shells[0].notes.append(precision_note({"agent": cfg.agent.precision}, shells[0].device))
        self.learning_starts = max(cfg.warmup_steps, 1)  # the first step after the warm-up learns
        self.reset_due: ResetSchedule = cfg.reset.schedule(cfg.total_steps, start=self.learning_starts)  # none last
        for shell in shells:
            shell.summary = lambda row: (f"return {row['eval_return']:9.1f} ± {row['eval_return_std']:7.1f} | "
                                         f"resets {row['reset_count']}")

    @property
    def step(self) -> int:
        """Env steps taken (by every seed)."""
        return self.shells[0].step

    def start(self) -> None:
        """Start every seed's shell (on resume: restore each seed's parts)."""
        start_shells(self.shells)

    def train(self) -> None:
        train(self)

    def evaluate(self, s: int) -> dict[str, Any]:
        """Seed ``s``'s evaluation, with its critics' and actor's plasticity on a uniform D_env batch."""
        out = self.learner.evaluate(s)
        buffer = self.learner.env_buffers[s]
        if self.cfg.diag.plasticity and len(buffer):
            out.update(self.learner.plasticity(s, buffer.sample(self.cfg.diag.batch, self.learner.diag_gens[s])))
        return out
