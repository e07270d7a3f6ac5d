"""The world model of a run of S seeds as one part, composed by MBPO and by the model-only probe as the
off-policy learner is for the agent (``agents/offpolicy.py``).

:class:`ModelLearner` owns the dynamics ensemble of S seeds (``mbpo/dynamics.py``), its optimizer and the
step graph of its minibatch step, trains it with the one trainer (``mbpo/trainer.py``), keeps each seed's
counters (trainings; gradient steps; ``stale``: reset and not retrained since), resets it (the paper's world
model reset, ``nn/reset.py``, each seed's block of members with that seed's generator) and measures its
plasticity. Each
seed's shell declares the seed's slice of the ensemble and optimizer and its counters, in the single-run
format, under the names a run's checkpoints have always used.
"""

from __future__ import annotations

from typing import Any

import torch

from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble
from primacy.mbpo.trainer import make_optimizer, minibatch_step, train_ensemble
from primacy.metrics.plasticity import plasticity
from primacy.nn.reset import ResetReport, ResetSpec, reset_
from primacy.nn.seed_slices import seed_views
from primacy.nn.step_graph import StepGraph
from primacy.run.counters import Counters
from primacy.run.metrics import Metric
from primacy.run.shell import RunShell

__all__ = ["MODEL_METRICS", "ModelLearner"]

Batch = dict[str, torch.Tensor]

MODEL_METRICS = [
    Metric("model_train_loss", "mean training loss (NLL + bounds + weight decay) of the last epoch"),
    Metric("model_train_nll", "mean Gaussian NLL of the last epoch"),
    Metric("model_holdout_mse", "holdout MSE of the mean prediction, mean over the elites"),
    Metric("model_holdout_mse_all", "holdout MSE of the mean prediction, mean over all members"),
    Metric("model_epochs", "epochs of the last model training"),
    Metric("model_updates", "gradient steps of the last model-training event (of all its trainings)"),
    Metric("model_best_epoch_mean", "members' mean epoch of their kept (best holdout) weights"),
    Metric("model_max_logvar", "mean learned upper log-variance bound"),
    Metric("model_min_logvar", "mean learned lower log-variance bound"),
    Metric("model_train_size", "training transitions of the last model training"),
    Metric("model_holdout_size", "holdout transitions of the last model training"),
    Metric("model_trainings", "model trainings so far"),
    Metric("model_updates_total", "gradient steps of the model so far (the compute axis of a model-UTD comparison)"),
]
"""The statistics of a model training (:meth:`ModelLearner.train`'s), as MBPO and the probe log them."""


class ModelLearner:
    """The dynamics ensemble of ``len(shells)`` seeds, its optimizer, step graph and counters.

    Args:
        obs_dim, act_dim: the env's dimensions.
        cfg: the model's settings (``model.*``).
        shells: each seed's run shell (declares its slices and counters, watches the ensemble).
        gens: each seed's main generator (training draws and reset draws).
        graphs: replay the full minibatch steps from a CUDA graph (on CUDA).
        counters_key: the checkpoint part of each seed's counters.
        counters: further counters a composer keeps beside ``trainings`` and ``stale`` (the probe's resets).
    """

    def __init__(self, obs_dim: int, act_dim: int, cfg: DynamicsConfig, shells: list[RunShell],
                 gens: list[torch.Generator], graphs: bool = False, counters_key: str = "model_counters",
                 **counters: Any):
        seeds = len(shells)
        self.cfg, self.gens = cfg, gens
        self.model = ProbabilisticEnsemble(obs_dim, act_dim, cfg, seeds=seeds).to(shells[0].device)
        self.optim = make_optimizer(self.model, cfg)
        self.graph = StepGraph(minibatch_step(self.model, self.optim, cfg), [self.model], [self.optim],
                               enabled=graphs)
        self.counters = [Counters(trainings=0, stale=False, updates=0, **counters) for _ in shells]
        for shell, model, optim, count in zip(shells, seed_views(self.model, seeds), seed_views(self.optim, seeds),
                                              self.counters, strict=True):
            shell.declare(model=model, model_optim=optim, **{counters_key: count})
            shell.watch("model", self.model.parameters)

    def init_seed(self, s: int, generator: torch.Generator | None = None) -> None:
        """Draw seed ``s``'s initial weights as its single run would (``run/seeding.py``'s ``init_per_seed``)."""
        self.model.init_seed(s, generator)

    def train(self, data: list[Batch]) -> list[dict[str, float]]:
        """A model-training event: fit every seed's ensemble on its ``data[s]`` (all of its D_env: early
        stopping, per-member best weights, elites), ``model.trainings_per_event`` times back to back (each on a
        fresh holdout split; more than once with ``model.utd_rule=repeat``, the paper's code); returns each
        seed's :data:`MODEL_METRICS`: the last training's, with the gradient steps of them all."""
        repeats = self.cfg.trainings_per_event
        updates = [0.0] * len(self.counters)
        for _ in range(repeats):
            stats = train_ensemble(self.model, self.optim, data, self.cfg, self.gens, graph=self.graph)
            updates = [u + st["updates"] for u, st in zip(updates, stats, strict=True)]
        out = []
        for st, n, counters in zip(stats, updates, self.counters, strict=True):
            counters.stale = False
            counters.trainings += repeats
            counters.updates += int(n)
            out.append({**{f"model_{k}": float(v) for k, v in st.items() if k != "seconds"},  # metrics.csv keeps
                        "model_updates": n, "model_trainings": counters.trainings,          # one clock (wall_s)
                        "model_updates_total": counters.updates})
        return out

    def reset(self, spec: ResetSpec) -> list[ResetReport]:
        """The paper's world model reset of every seed's ensemble (``spec``: layers, members, alpha, optimizer),
        each seed's fresh values drawn with its generator; marks each seed stale until its next training."""
        m, reports = self.model.members_per_seed, []
        for s, counters in enumerate(self.counters):
            reports.append(reset_(self.model.net, spec, generator=self.gens[s], optimizer=self.optim,
                                  block=(s * m, m)))
            counters.stale = True
        return reports

    @torch.no_grad()
    def plasticity(self, s: int, batch: Batch, threshold: float) -> dict[str, float]:
        """Seed ``s``'s dormant fraction, parameter norm and srank on the standardised inputs of ``batch``
        (``model_``-prefixed)."""
        x = self.model.standardise(batch["obs"], batch["act"], seed=s)
        return {f"model_{k}": v for k, v in plasticity(self.model.net, x, threshold, self.model.rows(s)).items()}
