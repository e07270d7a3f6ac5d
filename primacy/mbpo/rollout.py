"""Branched k-step model rollouts into the model buffer (MBPO, Janner et al. 2019, Alg. 2).

Start states are drawn uniformly from D_env; the current stochastic policy acts; the
dynamics ensemble predicts with one random elite per sample; branches that the
termination function ends are dropped before the next step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import torch

from primacy.data.replay import ReplayBuffer
from primacy.fields import at_least, need, positive, setting
from primacy.run.schedule import Linear

__all__ = ["RolloutConfig", "branched_rollout", "events_per_epoch", "model_buffer_capacity", "rollout_batch",
           "rollout_length"]


@dataclass(frozen=True)
class RolloutConfig:
    """Branched model rollouts into the model buffer (``rollout.*``)."""

    batch: int = setting(100_000, "start states per rollout event, drawn uniformly from the env buffer")
    every: int = setting(250, "env steps between rollout events when not coupled to model training")
    coupled: bool = setting(True, "roll out at every model training (the paper's code) instead of every `every` steps")
    min_epoch: int = setting(20, "epoch (epoch_length steps, counted after the warm-up) where k starts to grow")
    max_epoch: int = setting(100, "epoch where the rollout length reaches max_length")
    min_length: int = setting(1, "rollout length k before min_epoch")
    max_length: int = setting(15, "rollout length k after max_epoch")
    epoch_length: int = setting(1000, "env steps per epoch of the schedule and of the model buffer size")
    retain_epochs: int = setting(1, "epochs of rollouts the model buffer keeps")
    batch_per_epoch: bool = setting(False, "rollout.batch counts start states per epoch, shared by its rollout "
                                           "events: D_model's size then does not grow with the model UTD")

    def __post_init__(self) -> None:
        for name in ("batch", "every", "epoch_length", "retain_epochs", "min_length", "max_length"):
            positive(f"rollout.{name}", getattr(self, name))
        at_least("rollout.min_epoch", self.min_epoch, 0)
        need(self.min_length <= self.max_length, "rollout.min_length must be <= rollout.max_length")
        need(self.min_epoch <= self.max_epoch, "rollout.min_epoch must be <= rollout.max_epoch")

    @property
    def length_schedule(self) -> Linear:
        return Linear(self.min_epoch, self.max_epoch, self.min_length, self.max_length)


def rollout_length(steps: int, cfg: RolloutConfig) -> int:
    """Rollout length k after ``steps`` env steps of learning: linear in epochs
    (``steps // epoch_length``) from ``min_length`` at ``min_epoch`` to ``max_length`` at
    ``max_epoch``, truncated to an int (official MBPO's schedule). The MBPO loop passes the
    steps since the end of the warm-up: official MBPO and the paper's code count epochs from there."""
    return cfg.length_schedule(max(0, steps) // cfg.epoch_length)


def events_per_epoch(cfg: RolloutConfig, rollout_interval: int) -> int:
    """Rollout events in one epoch of ``epoch_length`` env steps."""
    return max(1, math.ceil(cfg.epoch_length / rollout_interval))


def rollout_batch(cfg: RolloutConfig, rollout_interval: int) -> int:
    """Start states per rollout event: ``batch``, or with ``batch_per_epoch`` its share of the epoch's."""
    if not cfg.batch_per_epoch:
        return cfg.batch
    return max(1, math.ceil(cfg.batch / events_per_epoch(cfg, rollout_interval)))


def model_buffer_capacity(length: int, cfg: RolloutConfig, rollout_interval: int) -> int:
    """Official MBPO's model buffer size: retain_epochs × k × start states per event × rollouts per epoch."""
    per_epoch = events_per_epoch(cfg, rollout_interval)
    return cfg.retain_epochs * length * rollout_batch(cfg, rollout_interval) * per_epoch


@torch.no_grad()
def branched_rollout(
    model,
    policy: Callable[[torch.Tensor], torch.Tensor],
    env_buffer: ReplayBuffer,
    model_buffer: ReplayBuffer,
    batch: int,
    length: int,
    termination_fn: Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor],
    generator: torch.Generator | None = None,
    seed: int = 0,
) -> dict[str, float]:
    """Roll the model out ``length`` steps from ``batch`` start states; add to ``model_buffer``.

    Args:
        model: a :class:`~primacy.mbpo.dynamics.ProbabilisticEnsemble` (``step(obs, act, generator, seed)``).
        policy: maps ``obs [N, o]`` to stochastic actions ``[N, a]`` in [-1, 1].
        env_buffer: D_env, start states are drawn from it uniformly.
        model_buffer: D_model, receives every predicted transition.
        batch: number of start states.
        length: rollout length k.
        termination_fn: ``(obs, act, next_obs) -> bool [N]``; ended branches are dropped.
        generator: drives start states and model sampling.
        seed: whose ensemble rolls out (of a seed-axis model).

    Returns:
        ``{"transitions": added, "mean_length": mean branch length, "reward": mean reward}``.
    """
    obs = env_buffer.get(env_buffer.sample_idx(batch, generator))["obs"]
    added, reward_sum = 0, torch.zeros((), device=obs.device)
    for _ in range(length):
        act = policy(obs)
        next_obs, rew = model.step(obs, act, generator=generator, seed=seed)
        done = termination_fn(obs, act, next_obs)
        model_buffer.add_batch({"obs": obs, "act": act, "rew": rew, "next_obs": next_obs, "done": done.float()})
        added += obs.shape[0]
        reward_sum += rew.sum()
        obs = next_obs[~done]
        if obs.shape[0] == 0:
            break
    return {
        "transitions": float(added),
        "mean_length": added / batch,
        "reward": float(reward_sum) / max(added, 1),
    }
