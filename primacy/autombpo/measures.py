"""Two of the AutoMBPO controller's state features, measured on the SAC agent (Lai et al. 2021).

- :func:`q_loss`: SAC's critic loss on a batch, computed as its update would (clipped double-Q
  target with the entropy term), without taking a step;
- :func:`policy_shift`: mean |π_old(a|s) − π(a|s)| over real transitions, the densities of the
  stored actions under the tanh-Gaussian policy before and after an epoch of updates.
"""

from __future__ import annotations

import torch

from primacy.agents.sac import LOG_STD_MAX, LOG_STD_MIN, SAC, tanh_gaussian_log_prob
from primacy.nn.ensemble import EnsembleMLP

__all__ = ["action_log_prob", "policy_shift", "q_loss"]

_EDGE = 1.0 - 1e-6


@torch.no_grad()
def q_loss(agent: SAC, batch: dict[str, torch.Tensor]) -> float:
    """``0.5 · Σ_critics mean (Q(s, a) − y)²`` with SAC's target ``y`` (as in :meth:`SAC.update`), of a
    one-seed agent on ``batch [B, ...]``."""
    b = {k: v.unsqueeze(0) for k, v in batch.items()}  # the agent's seed axis of one
    obs, rew, done, next_obs = b["obs"], b["rew"], b["done"], b["next_obs"]
    next_act, next_logp = agent._policy(next_obs)
    q_next = agent._q(agent.critic_target, next_obs, next_act).amin(-2)
    target = rew + agent.cfg.gamma * (1.0 - done.to(rew.dtype)) * (q_next - agent.alpha.unsqueeze(-1) * next_logp)
    q = agent._q(agent.critic, obs, b["act"])
    return float(0.5 * (q - target.unsqueeze(-2)).square().mean(-1).sum())


@torch.no_grad()
def action_log_prob(actor: EnsembleMLP, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Log-density ``[B]`` of the actions ``act`` in (−1, 1) under the tanh-Gaussian ``actor`` at ``obs``."""
    mean, log_std = actor(obs).float().squeeze(0).chunk(2, dim=-1)
    log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
    pre_tanh = torch.atanh(act.clamp(-_EDGE, _EDGE))
    return tanh_gaussian_log_prob((pre_tanh - mean) / log_std.exp(), log_std, pre_tanh)


def policy_shift(old_actor: EnsembleMLP, new_actor: EnsembleMLP, obs: torch.Tensor, act: torch.Tensor) -> float:
    """Mean over the transitions of ``|π_old(a|s) − π(a|s)|`` (densities of the stored actions)."""
    old = action_log_prob(old_actor, obs, act).exp()
    new = action_log_prob(new_actor, obs, act).exp()
    return float((old - new).abs().mean())
