"""Two of the AutoMBPO controller's state features, measured on the SAC agent as the original
code measures them (Lai et al. 2021, apexrl/autombpo ``mbpo.py``, read for facts).

- :func:`q_loss`: the mean over the two critics of SAC's critic loss ``0.5 · mean (Q(s, a) − y)²``
  (clipped double-Q target with the entropy term), without taking a step;
- :func:`policy_shift`: ``mean min(|π_behaviour(a|s) − π(a|s)|, 100)`` over real transitions, the
  densities of the stored actions under the policy that collected them (their stored
  log-probabilities) and under the current policy, each log-density first cleaned of NaN
  (→ 0) and clipped to [−100, 100].
"""

from __future__ import annotations

import torch

from primacy.agents.sac import SAC, squashed_log_prob
from primacy.nn.ensemble import EnsembleMLP

__all__ = ["SHIFT_CAP", "action_log_prob", "policy_shift", "q_loss"]

SHIFT_CAP = 100.0
"""The original's cap on each sample's density difference (and its clip of the log-densities)."""


@torch.no_grad()
def q_loss(agent: SAC, batch: dict[str, torch.Tensor], generator: torch.Generator) -> float:
    """The mean over the two critics of ``0.5 · mean (Q(s, a) − y)²``: :meth:`SAC.td_loss` (their sum) halved,
    of a one-seed agent on ``batch [B, ...]``; the next actions' noise comes from ``generator``."""
    return float(agent.td_loss({k: v.unsqueeze(0) for k, v in batch.items()}, generator)[0]) / 2


@torch.no_grad()
def action_log_prob(actor: EnsembleMLP, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Log-density ``[B]`` of the actions ``act`` in (−1, 1) under the tanh-Gaussian ``actor`` at ``obs``."""
    return squashed_log_prob(actor(obs).float().squeeze(0), act)


def _density(log_prob: torch.Tensor) -> torch.Tensor:
    return torch.nan_to_num(log_prob.float(), nan=0.0).clamp(-SHIFT_CAP, SHIFT_CAP).exp()


def policy_shift(stored_log_prob: torch.Tensor, actor: EnsembleMLP, obs: torch.Tensor, act: torch.Tensor) -> float:
    """``mean min(|exp(ℓ_stored) − exp(ℓ_now)|, 100)`` over the transitions, ``ℓ`` cleaned and clipped
    (see the module docstring); ``stored_log_prob [B]`` is each action's log-density when collected."""
    diff = (_density(stored_log_prob) - _density(action_log_prob(actor, obs, act))).abs()
    return float(diff.clamp(max=SHIFT_CAP).mean())
