"""Cutting the state of a seed-axis network (or its optimizer) into each seed's, and joining it back.

A network on a seed axis holds each seed's members as consecutive rows of every parameter
(seed ``s``: rows ``r·s … r·s + r − 1`` for ``r`` members per seed), or one entry per seed
(``r = 0``: row ``s``, e.g. SAC's ``log_alpha [S]``). Cutting seed ``s`` out gives the state of
the same network built for one seed; joining S such states gives the seed axis's back, exactly.
Adam's step counters are one per tensor: every seed must have taken the same number of steps.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any, Protocol

import torch
from torch import Tensor

__all__ = ["Rows", "SeedStates", "SeedView", "cut_module", "cut_optimizer", "join_modules", "join_optimizers",
           "seed_views"]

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


def _same_step(values: list[Tensor]) -> Tensor:
    if any(not torch.equal(v, values[0]) for v in values[1:]):
        raise ValueError("the seeds' optimizers have taken different numbers of steps")
    return values[0].clone()


def cut_optimizer(state: dict[str, Any], rows: int, s: int) -> dict[str, Any]:
    """Seed ``s``'s optimizer state; ``rows``: members per seed of every parameter (0: one entry per seed)."""
    return _optim([state], lambda k, vs: vs[0].clone() if k == _STEP else _cut(vs[0], rows, s))


def join_optimizers(states: list[dict[str, Any]], rows: int) -> dict[str, Any]:
    """The seed axis's optimizer state from each seed's (:func:`cut_optimizer`'s inverse)."""
    return _optim(states, lambda k, vs: _same_step(vs) if k == _STEP else _join(vs, rows))


Rows = int | Callable[[str], int]  # members per seed: one count, or one per state_dict key


def _rows_of(rows: Rows, key: str) -> int:
    return rows(key) if callable(rows) else rows


def cut_module(state: dict[str, Tensor], rows: Rows, s: int) -> dict[str, Tensor]:
    """Seed ``s``'s part of a module's ``state_dict``; ``rows``: members per seed (0: one entry per seed)."""
    return {k: _cut(v, _rows_of(rows, k), s) for k, v in state.items()}


def join_modules(states: list[dict[str, Tensor]], rows: Rows) -> dict[str, Tensor]:
    """The seed axis's module state from each seed's (:func:`cut_module`'s inverse)."""
    return {k: _join([st[k] for st in states], _rows_of(rows, k)) for k in states[0]}


class SeedStates(Protocol):
    """Something holding S seeds on a leading axis whose seeds' states are one-seed states."""

    def seed_state(self, s: int) -> dict[str, Any]: ...

    def load_seed_states(self, states: list[dict[str, Any]]) -> None: ...


class SeedView:
    """Seed ``s``'s checkpoint part of a :class:`SeedStates` object (see :func:`seed_views`): its
    ``state_dict`` is that seed's one-seed state; loading it waits until every seed's view has
    been loaded, then loads them all at once (restoring a group loads every member)."""

    def __init__(self, owner: SeedStates, s: int, pending: list[Any]):
        self.owner, self.s, self.pending = owner, s, pending

    def state_dict(self) -> dict[str, Any]:
        return self.owner.seed_state(self.s)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.pending[self.s] = state
        if all(p is not None for p in self.pending):
            states = list(self.pending)
            self.pending[:] = [None] * len(states)
            self.owner.load_seed_states(states)


def seed_views(owner: SeedStates, seeds: int) -> list[SeedView]:
    """One checkpoint part per seed of ``owner``: each seed's run directory checkpoints its own slice,
    in the one-seed format of single runs."""
    pending: list[Any] = [None] * seeds
    return [SeedView(owner, s, pending) for s in range(seeds)]
