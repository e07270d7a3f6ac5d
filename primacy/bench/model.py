"""``primacy bench --only model rollout``: the dynamics ensemble's training step and a rollout's model step."""

from __future__ import annotations

from collections.abc import Callable

import torch

from primacy.bench.common import ACT, OBS
from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble, make_optimizer, minibatch_step, train_epoch
from primacy.nn.step_graph import StepGraph

__all__ = ["model_step", "rollout_step"]


def model_step(device: torch.device, width: int, act: str, precision: str, graphs: bool = False
               ) -> Callable[[], int]:
    """Ten minibatch steps of the real ensemble training epoch (:func:`~primacy.mbpo.dynamics.train_epoch`,
    7 members, batch 256 each); with ``graphs`` (CUDA), each replayed from a CUDA graph as a training
    with ``cuda_graphs=true`` runs it."""
    cfg = DynamicsConfig(hidden=[width] * 4, act=act, precision=precision)
    model = ProbabilisticEnsemble(OBS, ACT, cfg).to(device)
    opt = make_optimizer(model, cfg)
    graph = StepGraph(minibatch_step(model, opt, cfg), [model], [opt]) if graphs else None
    x = torch.randn(20_000, OBS + ACT, device=device)
    y = torch.randn(20_000, 1 + OBS, device=device)
    gen = torch.Generator(device=device).manual_seed(0)

    def ten() -> int:
        order = torch.randint(x.shape[0], (cfg.members, 10 * cfg.batch_size), generator=gen, device=device)
        return train_epoch(model, opt, x, y, order, cfg, budget=10, graph=graph)[2]

    return ten


def rollout_step(device: torch.device, width: int, act: str, precision: str = "fp32", states: int = 100_000
                 ) -> Callable[[], int]:
    """One model step of ``states`` start states through the elites (a rollout event at k = 1)."""
    model = ProbabilisticEnsemble(OBS, ACT, DynamicsConfig(hidden=[width] * 4, act=act, precision=precision))
    model.to(device)
    obs, act = torch.randn(states, OBS, device=device), torch.rand(states, ACT, device=device) * 2 - 1
    gen = torch.Generator(device=device).manual_seed(0)

    def one() -> int:
        model.step(obs, act, generator=gen)
        return states

    return one
