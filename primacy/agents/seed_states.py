"""Moving SAC states on and off the seed axis (issue 12).

A seed-axis :class:`~primacy.agents.sac.SAC` (``seeds=S``) holds S agents on a leading axis:
actor member ``s``, critic members ``2s`` and ``2s + 1``, ``log_alpha[s]``, and the same
rows of every Adam moment. :func:`seed_state` cuts seed ``s`` out as the state of a one-agent
SAC (``seeds=0``), exactly what a single run's checkpoint holds, and :func:`stacked_state`
puts S such states back together. So each seed of a seed-axis run checkpoints into its own
run directory in the single-run format, and the seed axis restores bit-identically from them.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import torch
from torch import Tensor

__all__ = ["seed_state", "stacked_state"]

# members per seed of each network (the critics and their targets are twins)
_ROWS = {"actor": 1, "critic": 2, "critic_target": 2}
_OPTIMS = {"actor_optim": 1, "critic_optim": 2, "alpha_optim": 0}  # 0: log_alpha, one entry per seed
_STEP = "step"


def _cut(x: Tensor, rows: int, s: int) -> Tensor:
    return x[s].clone() if rows == 0 else x[rows * s: rows * (s + 1)].clone()


def _join(xs: list[Tensor], rows: int) -> Tensor:
    return torch.stack(xs) if rows == 0 else torch.cat(xs)


def _optim(states: list[dict[str, Any]], per_tensor: Callable[[str, list[Tensor]], Tensor]) -> dict[str, Any]:
    """An optimizer state dict whose per-parameter entries come from ``per_tensor(key, values)``."""
    first = states[0]
    if any(st["state"].keys() != first["state"].keys() for st in states):
        raise ValueError("the seeds' optimizer states hold different parameters (were they reset apart?)")
    out = {"param_groups": copy.deepcopy(first["param_groups"]), "state": {}}
    for i, entry in first["state"].items():
        out["state"][i] = {k: per_tensor(k, [st["state"][i][k] for st in states]) for k in entry}
    return out


def seed_state(state: dict[str, Any], s: int) -> dict[str, Any]:
    """Seed ``s``'s part of a seed-axis SAC's ``state_dict()``, shaped as a one-agent SAC's."""
    out: dict[str, Any] = {net: {k: _cut(v, rows, s) for k, v in state[net].items()} for net, rows in _ROWS.items()}
    out["log_alpha"] = state["log_alpha"][s].clone()
    for name, rows in _OPTIMS.items():
        out[name] = _optim([state[name]],
                           lambda k, vs, rows=rows: vs[0].clone() if k == _STEP else _cut(vs[0], rows, s))
    return out


def _same_step(values: list[Tensor]) -> Tensor:
    if any(not torch.equal(v, values[0]) for v in values[1:]):
        raise ValueError("the seeds' optimizers have taken different numbers of steps")
    return values[0].clone()


def stacked_state(states: list[dict[str, Any]]) -> dict[str, Any]:
    """The ``state_dict()`` of a seed-axis SAC whose seed ``s`` is ``states[s]`` (one-agent SAC states)."""
    out: dict[str, Any] = {net: {k: _join([st[net][k] for st in states], rows) for k in states[0][net]}
                           for net, rows in _ROWS.items()}
    out["log_alpha"] = torch.stack([st["log_alpha"] for st in states])
    for name, rows in _OPTIMS.items():
        out[name] = _optim([st[name] for st in states],
                           lambda k, vs, rows=rows: _same_step(vs) if k == _STEP else _join(vs, rows))
    return out
