"""Model error during training: MMSE and VME (the paper's Appendix A).

Given env transitions ``(s, a, s')`` and an ensemble of ``M`` members, each member ``i``
samples ``ŝ'_i ~ P̂_i(·|s, a)`` and

- MMSE = 1/M Σ_i 1/N Σ_j ‖s'_j − ŝ'_ij‖²  (model mean squared error);
- VME  = 1/M Σ_i 1/N Σ_j (Q(s'_j, π(s'_j)) − Q(ŝ'_ij, π(ŝ'_ij)))²  (value-aware model error),

with ``Q`` the current critic. Choices the paper leaves open: ``Q`` is the minimum of the
twin critics (the value SAC's targets use) and ``π`` is the deterministic policy
(``tanh`` of the mean), so VME measures the model and not the policy's sampling noise.
"""

from __future__ import annotations

from collections.abc import Callable

import torch

__all__ = ["mmse", "model_errors", "sample_members", "sample_next_obs", "vme"]


@torch.no_grad()
def sample_members(
    model, obs: torch.Tensor, act: torch.Tensor, generator: torch.Generator | None = None, seed: int = 0
) -> torch.Tensor:
    """``ŝ'`` from every member of seed ``seed``'s ensemble: ``[M, N, obs_dim]`` (obs + sampled Δ)."""
    mean, logvar = model(obs, act, seed=seed)
    return sample_next_obs(obs, mean, logvar, generator)


def sample_next_obs(obs: torch.Tensor, mean: torch.Tensor, logvar: torch.Tensor,
                    generator: torch.Generator | None = None) -> torch.Tensor:
    """``ŝ'`` ``[M, N, obs_dim]`` sampled from the members' predicted ``mean``/``logvar`` of ``(r, Δs)``."""
    noise = torch.randn(mean.shape, generator=generator, device=generator.device if generator else mean.device)
    delta = mean + noise.to(mean.device) * (0.5 * logvar).exp()
    return obs.unsqueeze(0) + delta[..., 1:]


def mmse(pred_next_obs: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    """MMSE of member predictions ``[M, N, D]`` against true ``s'`` ``[N, D]`` (a scalar)."""
    return (pred_next_obs - next_obs.unsqueeze(0)).square().sum(-1).mean()


def vme(
    pred_next_obs: torch.Tensor, next_obs: torch.Tensor, value: Callable[[torch.Tensor], torch.Tensor]
) -> torch.Tensor:
    """VME of member predictions ``[M, N, D]`` against ``s'`` ``[N, D]`` under ``value: [K, D] -> [K]``."""
    m, n, d = pred_next_obs.shape
    v_pred = value(pred_next_obs.reshape(m * n, d)).view(m, n)
    return (value(next_obs).unsqueeze(0) - v_pred).square().mean()


@torch.no_grad()
def model_errors(model, agent, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
                 seed: int = 0) -> dict[str, float]:
    """``{"mmse", "vme"}`` of seed ``seed``'s ensemble on ``batch`` (obs, act, next_obs) with its critic."""

    def value(obs: torch.Tensor) -> torch.Tensor:
        return agent.min_q(obs, agent.act(obs, deterministic=True, seed=seed), seed=seed)

    pred = sample_members(model, batch["obs"], batch["act"], generator, seed)
    return {"mmse": float(mmse(pred, batch["next_obs"])), "vme": float(vme(pred, batch["next_obs"], value))}
