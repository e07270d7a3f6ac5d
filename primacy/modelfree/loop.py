"""SAC alone with a high UTD ratio and agent resets: the model-free baseline (paper Sec. 3, Fig. 2).

Per env step: act (random during the warm-up, or a saved policy's with ``init.policy``) and
store in D_env; past the warm-up, ``agent.utd`` SAC updates on D_env batches; when due,
reset the whole agent (Nikishin et al. 2022: actor, critics, targets, temperature and their
optimizer states); when due, evaluate (with the critic's and actor's plasticity
diagnostics) and checkpoint.
"""

from __future__ import annotations

from typing import Any

from primacy.agents.offpolicy import AGENT_METRICS, OffPolicyLearner
from primacy.modelfree.config import SACRunConfig
from primacy.nn.ensemble import precision_note
from primacy.run.rundir import RunDir
from primacy.run.schedule import ResetSchedule
from primacy.run.shell import RunShell

__all__ = ["METRICS", "SACAlone", "train"]

METRICS = AGENT_METRICS


def standard_entropy(env_id: str, act_dim: int) -> float:
    """SAC's standard target entropy −|A| (Haarnoja et al. 2018; the resets paper's SAC), not MBPO's per-env values."""
    return -float(act_dim)


def train(run: SACAlone) -> None:
    """SAC with periodic agent resets, from ``run.shell.step`` to ``cfg.total_steps``."""
    cfg, shell = run.cfg, run.shell
    while shell.step < cfg.total_steps:
        metrics = run.learner.env_step()
        step = shell.step
        if step >= run.learning_starts:
            metrics |= run.learner.update(cfg.agent.utd)
        if run.reset_due(step):
            metrics |= run.learner.reset_agent()
        shell.end_step(metrics, run.evaluate)
    run.learner.finish()


class SACAlone:
    """One model-free SAC run: the shell and the SAC learner, nothing else."""

    def __init__(self, cfg: SACRunConfig, run_dir: RunDir, checkpoint: dict[str, Any] | None = None):
        self.cfg = cfg
        self.shell = RunShell(run_dir, cfg, METRICS, cfg.eval.every, checkpoint)
        self.learner = OffPolicyLearner(cfg, self.shell, standard_entropy)
        self.shell.notes.append(precision_note({"agent": cfg.agent.precision}, self.shell.device))
        self.learning_starts = max(cfg.warmup_steps, 1)  # the first step after the warm-up learns
        self.reset_due: ResetSchedule = cfg.reset.schedule(start=self.learning_starts)  # multiples of reset.interval
        self.shell.summary = lambda row: (f"return {row['eval_return']:9.1f} ± {row['eval_return_std']:7.1f} | "
                                          f"resets {row['reset_count']}")

    def train(self) -> None:
        train(self)

    def evaluate(self) -> dict[str, Any]:
        """Evaluation, with the critic's and actor's plasticity on a uniform D_env batch."""
        out = self.learner.evaluate()
        if self.cfg.diag.plasticity and len(self.learner.env_buffer):
            out.update(self.learner.plasticity(self.learner.env_buffer.sample(self.cfg.diag.batch,
                                                                              self.learner.diag_gen)))
        return out
