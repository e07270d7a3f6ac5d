"""``primacy bench --only sac``: the SAC update at Hopper sizes, as the loop runs it."""

from __future__ import annotations

from collections.abc import Callable

import torch

from primacy.agents.sac import SAC, SACConfig
from primacy.bench.common import ACT, BATCH, OBS
from primacy.nn.ensemble import Precision

__all__ = ["sac_step"]


def sac_step(device: torch.device, precision: str, graphs: bool = False,
             hidden: tuple[int, ...] = (256, 256, 256), dims: tuple[int, int] = (OBS, ACT)) -> Callable[[], int]:
    """Ten SAC updates (Hopper sizes, or observation and action widths ``dims``) on a pool of four batches;
    with ``graphs`` (CUDA), the ten as one :meth:`SAC.updates` replay of a CUDA graph, as the loop runs them."""
    obs, act = dims
    cfg = SACConfig(hidden=list(hidden), precision=Precision(precision))
    agent = SAC(obs, act, cfg, target_entropy=-1.0, device=device, graphs=graphs)
    pool = [{"obs": torch.randn(1, BATCH, obs, device=device), "act": torch.rand(1, BATCH, act, device=device) * 2 - 1,
             "rew": torch.randn(1, BATCH, device=device), "next_obs": torch.randn(1, BATCH, obs, device=device),
             "done": torch.zeros(1, BATCH, device=device)} for _ in range(4)]  # one seed
    stacked = {k: torch.stack([pool[i % 4][k] for i in range(10)]) for k in pool[0]}

    def ten() -> int:
        if graphs:
            agent.updates(stacked)
            return 10
        for i in range(10):
            agent.update(pool[i % 4])
        return 10

    return ten
