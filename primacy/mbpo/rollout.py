"""Branched k-step model rollouts into the model buffer (MBPO, Janner et al. 2019, Alg. 2).

Start states are drawn uniformly from D_env; the current stochastic policy acts; the
dynamics ensemble predicts with one random elite per sample; branches that the
termination function ends are dropped before the next step.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch

from primacy.config import RolloutConfig
from primacy.data.replay import ReplayBuffer

__all__ = ["branched_rollout", "model_buffer_capacity", "rollout_length"]


def rollout_length(env_step: int, cfg: RolloutConfig) -> int:
    """Rollout length k at ``env_step``: linear in epochs from ``min_length`` at ``min_epoch`` to
    ``max_length`` at ``max_epoch``, truncated to an int (official MBPO's schedule)."""
    epoch = env_step // cfg.epoch_length
    if cfg.max_epoch == cfg.min_epoch:
        frac = 1.0 if epoch >= cfg.max_epoch else 0.0
    else:
        frac = min(1.0, max(0.0, (epoch - cfg.min_epoch) / (cfg.max_epoch - cfg.min_epoch)))
    return int(cfg.min_length + frac * (cfg.max_length - cfg.min_length))


def model_buffer_capacity(length: int, cfg: RolloutConfig, rollout_interval: int) -> int:
    """Official MBPO's model buffer size: retain_epochs × k × batch × rollouts per epoch."""
    per_epoch = max(1, math.ceil(cfg.epoch_length / rollout_interval))
    return cfg.retain_epochs * length * cfg.batch * per_epoch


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
) -> dict[str, float]:
    """Roll the model out ``length`` steps from ``batch`` start states; add to ``model_buffer``.

    Args:
        model: a :class:`~primacy.mbpo.dynamics.ProbabilisticEnsemble` (``step(obs, act, generator)``).
        policy: maps ``obs [N, o]`` to stochastic actions ``[N, a]`` in [-1, 1].
        env_buffer: D_env, start states are drawn from it uniformly.
        model_buffer: D_model, receives every predicted transition.
        batch: number of start states.
        length: rollout length k.
        termination_fn: ``(obs, act, next_obs) -> bool [N]``; ended branches are dropped.
        generator: drives start states and model sampling.

    Returns:
        ``{"transitions": added, "mean_length": mean branch length, "reward": mean reward}``.
    """
    obs = env_buffer.get(env_buffer.sample_idx(batch, generator))["obs"]
    added, reward_sum = 0, torch.zeros((), device=obs.device)
    for _ in range(length):
        act = policy(obs)
        next_obs, rew = model.step(obs, act, generator=generator)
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
