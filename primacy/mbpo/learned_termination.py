"""``termination=learned``: a termination classifier trained with the dynamics model (``term.*``).

For a task with no exact termination function, MBPO's rollouts need ``terminated`` from a model.
Each seed has one classifier ``p(terminated | next_obs)`` (``term.inputs=all``: of
``obs‖act‖next_obs``), an MLP on its own standardised inputs, trained at every model training
on the same D_env with the real ``terminated`` flags (never the time limit's ``truncated``):

1. a holdout of the model's size (``model.holdout_ratio``, ``model.holdout_cap``) is drawn from
   the seed's generator after the dynamics model's training, and the scaler is refit on the rest;
2. ``term.updates`` Adam steps on minibatches of ``term.batch_size`` drawn with replacement from
   the training part, on the binary cross-entropy with **class balance**: each class carries half
   of the loss (weights ``n / (2·n_class)``), since a terminal transition is rare (about 1 in 100
   to 1,000 on Hopper once the agent walks);
3. the holdout's accuracy, precision and recall at ``term.threshold`` are the run's
   ``model_term_*`` metrics, beside the model's MSE. Precision counts as 1 with no predicted
   terminal and recall as 1 with no real one (nothing was wrong).

Balanced training predicts the odds of balanced classes, which overstates a rare terminal;
the decision takes part of that prior back: the logit used is ``logit − c·log(w_terminal / w_other)``
(``c = term.prior_correction``, the class weights of the seed's last training), and a branch ends
where its sigmoid exceeds ``term.threshold``. ``c = 0`` decides on the balanced odds (high
recall, low precision), ``c = 1`` on the calibrated odds (high precision, recall lagging while
the boundary is still soft). On a synthetic task with 1% terminal transitions, after 10 trainings
of 200 updates, precision/recall were 0.67/0.95 at ``c = 0``, 0.84/0.89 at ``c = 0.5`` (the
default) and 0.96/0.69 at ``c = 1`` (``tests/mbpo/test_learned_termination.py``).

The classifier is part of the
learned model but not of the dynamics network the paper resets: ``reset.target=model`` leaves it
as it is (the paper's runs use exact termination functions, so it is silent on this).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from primacy.envs.termination import TerminationFn
from primacy.fields import in_range, positive, setting, widths
from primacy.mbpo.dynamics import DynamicsConfig, mean_std
from primacy.mbpo.trainer import holdout_split
from primacy.nn.ensemble import EnsembleMLP, init_block_
from primacy.nn.seed_slices import cut_module, cut_optimizer, join_modules, join_optimizers
from primacy.run.metrics import Metric

__all__ = ["TERMINATION_LEARNED", "TERM_METRICS", "TermInputs", "TerminationConfig", "TerminationHead",
           "holdout_scores", "make_term_optimizer", "train_termination"]

TERMINATION_LEARNED = "learned"

TERM_METRICS = [
    Metric("model_term_accuracy", "learned termination: holdout accuracy at term.threshold"),
    Metric("model_term_precision", "learned termination: holdout precision (1 with no predicted terminal)"),
    Metric("model_term_recall", "learned termination: holdout recall (1 with no real terminal)"),
    Metric("model_term_positive_rate", "learned termination: fraction of terminal transitions in the holdout"),
    Metric("model_term_loss", "learned termination: class-balanced BCE of the last minibatch"),
]


class TermInputs(str, Enum):
    next_obs = "next_obs"  # the state reached (gymnasium: terminated = a terminal state was reached)
    all = "all"  # obs, act and next_obs


@dataclass(frozen=True)
class TerminationConfig:
    """The learned termination classifier of ``termination=learned`` (``term.*``)."""

    hidden: list[int] = setting([200, 200], "hidden layer widths of the classifier")
    inputs: TermInputs = setting(TermInputs.next_obs, "what it reads: next_obs (the state reached) | all "
                                                      "(obs, act and next_obs)")
    lr: float = setting(1e-3, "Adam learning rate")
    batch_size: int = setting(256, "minibatch size")
    updates: int = setting(200, "Adam steps per model training")
    threshold: float = setting(0.5, "a branch ends where the predicted probability of termination exceeds this")
    prior_correction: float = setting(0.5, "share of the class balance's log-prior taken out of the logit before "
                                           "the threshold: 0 = balanced odds (recall), 1 = calibrated (precision)")

    def __post_init__(self) -> None:
        widths("term.hidden", self.hidden)
        for name in ("lr", "batch_size", "updates"):
            positive(f"term.{name}", getattr(self, name))
        in_range("term.threshold", self.threshold, 0.0, 1.0, open_low=True)
        in_range("term.prior_correction", self.prior_correction, 0.0, 1.0)


def _features(obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor, inputs: TermInputs) -> torch.Tensor:
    return next_obs if TermInputs(inputs) is TermInputs.next_obs else torch.cat([obs, act, next_obs], dim=-1)


class TerminationHead(nn.Module):
    """One termination classifier per seed, on one member axis (member ``s`` is seed ``s``'s).

    Shapes:
        :meth:`logits` of seed ``s`` maps ``obs [N, o]``, ``act [N, a]``, ``next_obs [N, o]`` to ``[N]``.
    """

    def __init__(self, obs_dim: int, act_dim: int, cfg: TerminationConfig, seeds: int = 1):
        super().__init__()
        self.cfg, self.seeds = cfg, seeds
        in_dim = obs_dim if TermInputs(cfg.inputs) is TermInputs.next_obs else 2 * obs_dim + act_dim
        self.net = EnsembleMLP(seeds, in_dim, cfg.hidden, 1)
        self.register_buffer("input_mean", torch.zeros(seeds, in_dim))
        self.register_buffer("input_std", torch.ones(seeds, in_dim))
        self.register_buffer("logit_shift", torch.zeros(seeds))  # log(w_terminal / w_other) of the last training
        self._cut = math.log(cfg.threshold / (1.0 - cfg.threshold)) if cfg.threshold < 1.0 else math.inf

    def features(self, obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        return _features(obs, act, next_obs, self.cfg.inputs)

    def logits(self, obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor, seed: int) -> torch.Tensor:
        """The logits the decision reads (``term.prior_correction`` of the balance's prior taken out)."""
        x = (self.features(obs, act, next_obs) - self.input_mean[seed]) / self.input_std[seed]
        return self.net(x.unsqueeze(0), torch.tensor([seed], device=x.device))[0, :, 0] - self.shift(seed)

    def shift(self, seed: int) -> torch.Tensor:
        return self.cfg.prior_correction * self.logit_shift[seed]

    def fn(self, seed: int) -> TerminationFn:
        """Seed ``seed``'s termination function for rollouts: ``logit > logit(term.threshold)``."""

        @torch.no_grad()
        def terminated(obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
            return self.logits(obs, act, next_obs, seed) > self._cut

        return terminated

    def init_seed(self, s: int, generator: torch.Generator | None = None) -> None:
        """Draw seed ``s``'s initial weights as a one-seed head built now would."""
        init_block_(self.net, s, 1, generator)

    # ------------------------------------------------------------------ one seed's checkpoint
    @staticmethod
    def state_rows(key: str) -> int:
        return 1 if key.startswith("net.") else 0

    def seed_state(self, s: int) -> dict[str, torch.Tensor]:
        return cut_module(self.state_dict(), self.state_rows, s)

    def load_seed_states(self, states: list[dict[str, torch.Tensor]]) -> None:
        if len(states) != self.seeds:
            raise ValueError(f"{len(states)} seed states for a termination head of {self.seeds} seeds")
        self.load_state_dict(join_modules(states, self.state_rows))


class TermOptimizer:
    """Adam over a :class:`TerminationHead` (every seed steps at every update), checkpointed per seed."""

    def __init__(self, head: TerminationHead, lr: float):
        self.head, self.optim = head, torch.optim.Adam(head.net.parameters(), lr=lr)

    def seed_state(self, s: int) -> dict[str, Any]:
        return cut_optimizer(self.optim.state_dict(), 1, s)

    def load_seed_states(self, states: list[dict[str, Any]]) -> None:
        self.optim.load_state_dict(join_optimizers(states, 1))


def make_term_optimizer(head: TerminationHead) -> TermOptimizer:
    return TermOptimizer(head, head.cfg.lr)


def holdout_scores(pred: torch.Tensor, real: torch.Tensor) -> dict[str, float]:
    """Accuracy, precision and recall of bool predictions against the real flags (module docstring: the
    convention without positives)."""
    tp = float((pred & real).sum())
    predicted, actual, n = float(pred.sum()), float(real.sum()), max(real.numel(), 1)
    return {"accuracy": float((pred == real).sum()) / n, "precision": tp / predicted if predicted else 1.0,
            "recall": tp / actual if actual else 1.0, "positive_rate": actual / n}


def train_termination(head: TerminationHead, optimizer: TermOptimizer, data: Sequence[dict[str, torch.Tensor]],
                      model_cfg: DynamicsConfig, generators: Sequence[torch.Generator]) -> list[dict[str, float]]:
    """Train every seed's classifier on its D_env ``data[s]`` (``obs``, ``act``, ``next_obs``, ``done``),
    ``generators[s]`` drawing its holdout and minibatches (module docstring); each seed's holdout metrics."""
    cfg, s_count = head.cfg, head.seeds
    xs, ys, ws, holds = [], [], [], []
    for s, (d, gen) in enumerate(zip(data, generators, strict=True)):
        x, y = head.features(d["obs"], d["act"], d["next_obs"]), d["done"].reshape(-1).float()
        hold, train = holdout_split(x.shape[0], model_cfg, gen, x.device)
        mean, std = mean_std(x[train])
        head.input_mean[s].copy_(mean)
        head.input_std[s].copy_(std)
        x = (x - head.input_mean[s]) / head.input_std[s]
        pos = float(y[train].sum())
        n = train.numel()
        w_pos, w_neg = (n / (2 * pos) if pos else 0.0), (n / (2 * (n - pos)) if n - pos else 0.0)
        if not pos or pos == n:  # one class only: plain BCE on it
            w_pos = w_neg = 1.0
        head.logit_shift[s] = math.log(w_pos / w_neg)
        idx = torch.randint(n, (cfg.updates, cfg.batch_size), generator=gen, device=gen.device).to(x.device)
        rows = train[idx]  # [U, B] rows of this seed's data
        xs.append(x[rows])
        ys.append(y[rows])
        ws.append(torch.where(y[rows] > 0.5, w_pos, w_neg))
        holds.append((x[hold] if hold.numel() else x[train], y[hold] if hold.numel() else y[train]))
    x_all, y_all, w_all = torch.stack(xs, 1), torch.stack(ys, 1), torch.stack(ws, 1)  # [U, S, B, ...]
    loss = torch.zeros(s_count, device=x_all.device)
    for u in range(cfg.updates):
        logits = head.net(x_all[u])[..., 0]  # [S, B]
        per = F.binary_cross_entropy_with_logits(logits, y_all[u], weight=w_all[u], reduction="none")
        loss = per.mean(1)
        optimizer.optim.zero_grad(set_to_none=True)
        loss.sum().backward()
        optimizer.optim.step()
    out = []
    with torch.no_grad():
        for s, (x, y) in enumerate(holds):
            logits = head.net(x.unsqueeze(0), torch.tensor([s], device=x.device))[0, :, 0] - head.shift(s)
            scores = holdout_scores(logits > head._cut, y > 0.5)
            out.append({**{f"term_{k}": v for k, v in scores.items()}, "term_loss": float(loss[s])})
    return out
