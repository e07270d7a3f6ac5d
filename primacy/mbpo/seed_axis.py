"""MBPO for several seeds in one process: ``primacy train mbpo seeds=0,1,2,3,4`` (issue 12).

Each seed is an :class:`~primacy.mbpo.loop.MBPO` of its own (shell, run directory, env, D_env,
D_model, generators, counters, its one-agent SAC and its one-seed ensemble and Adam, each built
as a single run builds them). Two seed axes do the heavy work for all of them at once:

- :class:`~primacy.agents.seed_axis.AgentSeedAxis`: acting and the UTD updates, each seed on its
  own mixed D_env ∪ D_model batches;
- :class:`ModelSeedAxis`: the model trainings, one batched pass over all seeds' members per epoch
  with each seed's own split, scaler, bootstrap, early stopping, elites and Adam step counts
  (``mbpo/seed_training.py``).

Rollouts, diagnostics, evaluations and resets run per seed on each seed's own parts, which the
seed axes copy out first (and take back after a reset), so each seed's checkpoint, ``metrics.csv``
and ``policy.pt`` are a single run's. The loop is Algorithm 1 in the order of ``mbpo/loop.py``.
"""

from __future__ import annotations

from typing import Any

from primacy.agents.seed_axis import AgentSeedAxis
from primacy.mbpo.config import MBPOConfig, ResetTarget
from primacy.mbpo.dynamics import ProbabilisticEnsemble
from primacy.mbpo.loop import MBPO
from primacy.mbpo.seed_training import ensemble_rows, seed_optimizer, train_seed_ensembles
from primacy.nn.seed_slices import cut_module, join_modules
from primacy.run.rundir import RunDir
from primacy.run.seed_group import build_members, start_shells
from primacy.run.shell import end_steps

__all__ = ["MBPOSeedAxis", "ModelSeedAxis"]

Metrics = list[dict[str, Any]]


class ModelSeedAxis:
    """The seeds' dynamics ensembles as one seed-axis ensemble (see the module docstring)."""

    def __init__(self, runs: list[MBPO], cfg: MBPOConfig):
        self.runs, self.cfg = runs, cfg
        one = runs[0]
        self.model = ProbabilisticEnsemble(one.learner.obs_dim, one.learner.act_dim, cfg.model,
                                           seeds=len(runs)).to(one.shell.device)
        self.optim = seed_optimizer(self.model, cfg.model)
        self._rows = lambda key: ensemble_rows(key, cfg.model.members)

    def stack(self) -> None:
        """Take every seed's ensemble and its Adam state into the seed axis."""
        self.model.load_state_dict(join_modules([r.model.state_dict() for r in self.runs], self._rows))
        self.optim.load_seed_states([r.model_optim.state_dict() for r in self.runs])

    def copy_out(self) -> None:
        """Give each seed's ensemble and Adam their slices of the seed axis."""
        state = self.model.state_dict()
        for s, r in enumerate(self.runs):
            r.model.load_state_dict(cut_module(state, self._rows, s))
            r.model_optim.load_state_dict(self.optim.seed_state(s))

    def train(self) -> list[dict[str, float]]:
        """One model training of every seed on its D_env; the seeds' ensembles get the results."""
        data = [r.learner.env_buffer.all() for r in self.runs]
        stats = train_seed_ensembles(self.model, self.optim, data, self.cfg.model, [r.gen for r in self.runs])
        self.copy_out()
        return stats


def _merge(metrics: Metrics, more: Metrics) -> Metrics:
    return [m | n for m, n in zip(metrics, more, strict=True)]


class MBPOSeedAxis:
    """S seeds of one MBPO config in one process (see the module docstring).

    Args:
        cfgs: one config per seed, equal but for ``seed`` and ``run.dir``.
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's checkpoint when resuming (all at one env step), else ``None``.
    """

    def __init__(self, cfgs: list[MBPOConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        self.cfg = cfg = cfgs[0]
        self.runs = build_members(MBPO, cfgs, run_dirs, checkpoints)
        self.shells = [r.shell for r in self.runs]
        self.agents = AgentSeedAxis([r.learner for r in self.runs], cfg)
        self.models = ModelSeedAxis(self.runs, cfg)

    @property
    def shell(self) -> Any:
        return self.shells[0]

    def start(self) -> None:
        """Start every seed's shell (restoring it on resume), then stack the seeds' agents and ensembles."""
        start_shells(self.shells)
        self.agents.stack()
        self.models.stack()

    def copy_out(self) -> None:
        """Every seed's agent and ensemble as the seed axes hold them (before evaluations and checkpoints)."""
        self.agents.copy_out()
        self.models.copy_out()

    def train_models(self) -> Metrics:
        stats = self.models.train()
        self.agents.copy_out()  # the diagnostics' VME values each seed's model error with its own critic
        return [r.trained(st) for r, st in zip(self.runs, stats, strict=True)]

    def rollouts(self) -> Metrics:
        """Each seed's branched rollouts with its own ensemble and policy (a stale model retrains first)."""
        metrics = self.train_models() if self.runs[0].counters.stale else [{} for _ in self.runs]
        self.agents.copy_out()
        return _merge(metrics, [r.rollout() for r in self.runs])

    def resets(self) -> Metrics:
        """The agent reset, or each seed's model reset drawn with its own generator, then stacked back."""
        if self.cfg.reset.target is ResetTarget.agent:
            return self.agents.reset_agents()
        self.models.copy_out()
        metrics = [r.reset() for r in self.runs]
        self.models.stack()
        return metrics

    def train(self) -> None:
        """Algorithm 1 for every seed, from the shells' env step to ``total_steps``."""
        when, agents = self.runs[0].cadence, self.agents
        evaluate = [r.evaluate for r in self.runs]
        mixers = [r.mixer for r in self.runs]
        while self.shell.step < self.cfg.total_steps:
            metrics = agents.env_steps(self.shell.step)
            step = self.shell.step
            if when.model(step):
                metrics = _merge(metrics, self.train_models())
            if when.rollout(step):
                metrics = _merge(metrics, self.rollouts())
            if when.learning(step):
                metrics = _merge(metrics, agents.update(self.cfg.agent.utd, mixers))
            if when.reset(step):
                metrics = _merge(metrics, self.resets())
            end_steps(self.shells, metrics, evaluate, before_io=self.copy_out)
        self.copy_out()
        for r in self.runs:
            r.learner.finish()
