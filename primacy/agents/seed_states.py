"""Moving SAC states on and off the seed axis (issue 12).

A seed-axis :class:`~primacy.agents.sac.SAC` (``seeds=S``) holds S agents on a leading axis:
actor member ``s``, critic members ``2s`` and ``2s + 1``, ``log_alpha[s]``, and the same
rows of every Adam moment. :func:`seed_state` cuts seed ``s`` out as the state of a one-agent
SAC (``seeds=0``), exactly what a single run's checkpoint holds, and :func:`stacked_state`
puts S such states back together. So each seed of a seed-axis run checkpoints into its own
run directory in the single-run format, and the seed axis restores bit-identically from them.
"""

from __future__ import annotations

from typing import Any

import torch

from primacy.nn.seed_slices import cut_module, cut_optimizer, join_modules, join_optimizers

__all__ = ["seed_state", "stacked_state"]

# members per seed of each network (the critics and their targets are twins)
_ROWS = {"actor": 1, "critic": 2, "critic_target": 2}
_OPTIMS = {"actor_optim": 1, "critic_optim": 2, "alpha_optim": 0}  # 0: log_alpha, one entry per seed


def seed_state(state: dict[str, Any], s: int) -> dict[str, Any]:
    """Seed ``s``'s part of a seed-axis SAC's ``state_dict()``, shaped as a one-agent SAC's."""
    out: dict[str, Any] = {net: cut_module(state[net], rows, s) for net, rows in _ROWS.items()}
    out["log_alpha"] = state["log_alpha"][s].clone()
    for name, rows in _OPTIMS.items():
        out[name] = cut_optimizer(state[name], rows, s)
    return out


def stacked_state(states: list[dict[str, Any]]) -> dict[str, Any]:
    """The ``state_dict()`` of a seed-axis SAC whose seed ``s`` is ``states[s]`` (one-agent SAC states)."""
    out: dict[str, Any] = {net: join_modules([st[net] for st in states], rows)
                           for net, rows in _ROWS.items()}
    out["log_alpha"] = torch.stack([st["log_alpha"] for st in states])
    for name, rows in _OPTIMS.items():
        out[name] = join_optimizers([st[name] for st in states], rows)
    return out
