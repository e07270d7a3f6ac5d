"""Plasticity diagnostics of a network with a member axis (REFERENCE §4).

- Dormant-unit fraction (ReDo, Sokar et al. 2023): unit ``i`` of a hidden layer scores
  ``s_i = E|h_i| / mean_j E|h_j|`` over a batch; it is dormant when ``s_i <= threshold``.
  The fraction is taken over all hidden units of all layers, per member, then averaged.
- Parameter norm: ``sqrt(Σ p²)`` over every parameter.
- Effective rank of the last hidden features (srank, Kumar et al. 2021): the smallest
  ``k`` whose top-``k`` singular values hold ``1 − delta`` of their sum, per member, averaged.
"""

from __future__ import annotations

import torch

from primacy.nn.ensemble import EnsembleMLP
from primacy.run.metrics import Metric

__all__ = ["dormant_fraction", "effective_rank", "hidden_activations", "parameter_norm", "plasticity",
           "plasticity_metrics"]


def plasticity_metrics(net: str, where: str) -> list[Metric]:
    """The three declared metrics :func:`plasticity` gives for network ``net``, measured ``where``."""
    return [Metric(f"{net}_dormant", f"fraction of dormant units of the {net} (ReDo score <= threshold) {where}"),
            Metric(f"{net}_param_norm", f"L2 norm of all {net} parameters"),
            Metric(f"{net}_srank", f"effective rank (srank, delta 0.01) of the {net}'s last hidden features {where}")]


@torch.no_grad()
def hidden_activations(net: EnsembleMLP, x: torch.Tensor, members: torch.Tensor | None = None
                       ) -> list[torch.Tensor]:
    """Post-activation outputs of every hidden layer, each ``[M, B, width]`` (``[E, B, width]`` for ``members``)."""
    if x.dim() == 2:
        x = x.unsqueeze(0).expand(net.members if members is None else members.numel(), *x.shape)
    out = []
    for layer in net.hidden:
        x = net.act(layer(x, members))
        out.append(x)
    return out


def dormant_fraction(activations: list[torch.Tensor], threshold: float = 0.0) -> float:
    """Fraction of hidden units with ReDo score ``<= threshold`` (mean over members)."""
    dormant, total = 0.0, 0
    for h in activations:
        mean_abs = h.abs().mean(1)  # [M, width]
        score = mean_abs / mean_abs.mean(-1, keepdim=True).clamp_min(1e-9)
        dormant += float((score <= threshold).float().sum(-1).mean())
        total += h.shape[-1]
    return dormant / total


def effective_rank(features: torch.Tensor, delta: float = 0.01) -> float:
    """srank of ``features [M, B, H]`` (or ``[B, H]``), averaged over members."""
    if features.dim() == 2:
        features = features.unsqueeze(0)
    s = torch.linalg.svdvals(features.float())  # [M, min(B, H)]
    cum = s.cumsum(-1) / s.sum(-1, keepdim=True).clamp_min(1e-12)
    return float(((cum < 1 - delta).sum(-1) + 1).float().mean())


def parameter_norm(module: torch.nn.Module, members: torch.Tensor | None = None) -> float:
    """``sqrt(Σ p²)`` over every parameter of ``module`` (of the rows ``members`` of each: a member axis)."""
    params = [p.detach() if members is None else p.detach()[members] for p in module.parameters()]
    return float(torch.sqrt(sum(p.float().square().sum() for p in params)))


@torch.no_grad()
def plasticity(net: EnsembleMLP, x: torch.Tensor, threshold: float = 0.0, members: torch.Tensor | None = None
               ) -> dict[str, float]:
    """``{"dormant", "param_norm", "srank"}`` of ``net`` (of its ``members``: one seed's) on inputs ``x``."""
    acts = hidden_activations(net, x, members)
    return {"dormant": dormant_fraction(acts, threshold), "param_norm": parameter_norm(net, members),
            "srank": effective_rank(acts[-1])}
