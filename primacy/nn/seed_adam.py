"""Adam for a network on a seed axis: each seed's rows stepped with its own step count.

``torch.optim.Adam`` keeps one step counter per tensor, but the seeds of a seed-axis network
(``nn/seed_slices.py``: seed ``s``'s members are rows ``r·s … r·s + r − 1``) may take different
numbers of steps, e.g. when their model trainings stop at different epochs. :class:`SeedAdam`
keeps each seed's step counters apart and steps only the seeds marked ``active``: it calls
PyTorch's functional Adam (fused where the device has it) on each active seed's slices of the
parameters, gradients and moments, so a seed's rows follow exactly the update a one-seed Adam
of the same settings would make, and an inactive seed's parameters, moments and step counts
do not move at all. Its state cuts into, and joins from, each seed's ``torch.optim.Adam``
state dict (:meth:`seed_state`, :meth:`load_seed_states`).

It is a ``torch.optim.Optimizer``: its ``state`` maps each parameter to ``exp_avg`` and ``exp_avg_sq`` (every
seed's rows) and ``step.<s>``, seed ``s``'s step count (one shared tensor while every seed has taken every
step), so code written against ``torch.optim.Adam``'s state (the reset operator, the step graph) reads and
writes it as it is.
"""

from __future__ import annotations

import copy
from typing import Any

import torch
from torch.optim.adam import adam

__all__ = ["SeedAdam"]

_MOMENTS = ("exp_avg", "exp_avg_sq")


class SeedAdam(torch.optim.Optimizer):
    """Adam over ``template``'s parameter groups for ``seeds`` seeds (see the module docstring).

    Args:
        template: a ``torch.optim.Adam`` over the seed-axis network (its groups, learning rate,
            betas, eps and coupled weight decays are used; its state is not).
        rows: members per seed of each parameter, in the order of the template's groups
            (0: one entry per seed, at row ``s``).
        seeds: the number of seeds ``S``.
        shapes: each parameter's shape in one seed's state (default: its rows' shape).
    """

    def __init__(self, template: torch.optim.Adam, rows: list[int], seeds: int,
                 shapes: list[torch.Size] | None = None):
        if template.defaults.get("amsgrad") or template.defaults.get("decoupled_weight_decay"):
            raise ValueError("SeedAdam implements Adam with coupled weight decay, without amsgrad")
        super().__init__(template.param_groups, dict(template.defaults))
        self._group_state = template.state_dict()["param_groups"]  # a one-seed Adam's, for seed_state
        self.params = [p for g in self.param_groups for p in g["params"]]
        if len(rows) != len(self.params):
            raise ValueError(f"rows has {len(rows)} entries for {len(self.params)} parameters")
        self.rows, self.seeds, self.shapes = rows, seeds, shapes
        self.active = [True] * seeds
        self.together = True  # every seed has taken every step: the seeds share their step tensors
        self._fused = self.params[0].device.type in ("cpu", "cuda")
        self._index = index = {id(p): i for i, p in enumerate(self.params)}
        self._indices = [[index[id(p)] for p in g["params"]] for g in self.param_groups]  # per group

    def _one(self, i: int, t: torch.Tensor) -> torch.Tensor:
        return t if self.shapes is None else t.reshape(self.shapes[i])

    def _rows(self, i: int, s: int) -> slice | int:
        r = self.rows[i]
        return s if r == 0 else slice(r * s, r * (s + 1))

    def _held(self) -> list[tuple[int, dict[str, Any]]]:
        """The parameters with state, by index, and their state."""
        return [(i, st) for i, p in enumerate(self.params) if (st := self.state.get(p))]

    def restart(self, param: torch.Tensor, rows: torch.Tensor) -> None:
        """Forget the state of ``rows`` of ``param`` (whole seeds' rows): zero moments and step count 0,
        exactly a new optimizer for those seeds' rows (the reset operator's ``optimizer=fresh``)."""
        i = self._index[id(param)]
        r = self.rows[i] or 1
        seeds = sorted({int(x) // r for x in rows.tolist()})
        if sorted(rows.tolist()) != [x for s in seeds for x in range(r * s, r * (s + 1))]:
            raise ValueError("SeedAdam restarts whole seeds' rows only")
        if len(seeds) < self.seeds:
            self._apart()
        st = self.state.get(param)
        if st:
            for k in _MOMENTS:
                st[k].index_fill_(0, rows.to(st[k].device), 0)
            for s in seeds:
                st[f"step.{s}"].zero_()
        self._rejoin()  # every seed restarted alike (a reset of each seed in turn): together again

    def _rejoin(self) -> None:
        """Share the step tensors again when every active seed counts the same steps of every parameter, so
        the seeds step as one fused call (as a resumed run, whose loaded counts are equal, does)."""
        if self.together or not all(self.active):
            return
        held = self._held()
        if all(torch.equal(st[f"step.{s}"].cpu(), st["step.0"].cpu()) for _, st in held for s in range(self.seeds)):
            self.together = True
            for _, st in held:
                st.update({f"step.{s}": st["step.0"] for s in range(self.seeds)})

    def zero_grad(self, set_to_none: bool = True) -> None:
        for p in self.params:
            p.grad = None

    def _apart(self) -> None:
        """From now on each seed counts its own steps (its step tensors are no longer shared)."""
        if self.together:
            self.together = False
            for _, st in self._held():
                st.update({f"step.{s}": st["step.0"].clone() for s in range(1, self.seeds)})

    def _new_state(self, p: torch.Tensor) -> dict[str, torch.Tensor]:
        shared = torch.zeros((), dtype=torch.float32, device=p.device if self._fused else "cpu")
        return {**{k: torch.zeros_like(p, memory_format=torch.preserve_format) for k in _MOMENTS},
                **{f"step.{s}": shared if self.together else shared.clone() for s in range(self.seeds)}}

    @torch.no_grad()
    def step(self, closure: None = None) -> None:  # type: ignore[override]
        """One Adam step of every active seed's rows (parameters with a gradient). While every seed has
        taken every step, one fused call per group steps all seeds' rows (a single run: exactly
        ``torch.optim.Adam``'s call); once they part, each active seed's rows are stepped apart."""
        if not all(self.active):
            self._apart()
        for g, indices in zip(self.param_groups, self._indices, strict=True):
            live = [i for i in indices if self.params[i].grad is not None]
            for i in live:
                p = self.params[i]
                if not self.state.get(p):
                    self.state[p] = self._new_state(p)
            if not live:
                continue
            states = [self.state[self.params[i]] for i in live]
            options = dict(fused=self._fused or None, amsgrad=False, beta1=g["betas"][0], beta2=g["betas"][1],
                           lr=g["lr"], weight_decay=g["weight_decay"], eps=g["eps"], maximize=False)
            if self.together:
                adam([self.params[i] for i in live], [self.params[i].grad for i in live],
                     [st["exp_avg"] for st in states], [st["exp_avg_sq"] for st in states], [],
                     [st["step.0"] for st in states], **options)
                continue
            for s in range(self.seeds):
                if not self.active[s]:
                    continue
                views = [(self.params[i][self._rows(i, s)], self.params[i].grad[self._rows(i, s)],
                          st["exp_avg"][self._rows(i, s)], st["exp_avg_sq"][self._rows(i, s)], st[f"step.{s}"])
                         for i, st in zip(live, states, strict=True)]
                params, grads, m, v, steps = map(list, zip(*views, strict=True))
                adam(params, grads, m, v, [], steps, **options)

    # ------------------------------------------------------------------ seed states
    def seed_state(self, s: int) -> dict[str, Any]:
        """Seed ``s``'s state as the ``state_dict()`` of a ``torch.optim.Adam`` over the one-seed network."""
        state = {i: {"step": st[f"step.{s}"].clone(), **{k: self._one(i, st[k][self._rows(i, s)]).clone()
                                                        for k in _MOMENTS}}
                 for i, st in self._held()}
        return {"state": state, "param_groups": copy.deepcopy(self._group_state)}

    def load_seed_states(self, states: list[dict[str, Any]]) -> None:
        """Take each seed's ``torch.optim.Adam`` state dict (:meth:`seed_state`'s inverse)."""
        keys = states[0]["state"].keys()
        if any(st["state"].keys() != keys for st in states):
            raise ValueError("the seeds' optimizer states hold different parameters (were they reset apart?)")
        self.state.clear()
        for i in keys:
            p = self.params[i]
            entry: dict[str, torch.Tensor] = {}
            for k in _MOMENTS:
                parts = [st["state"][i][k].to(p.device, p.dtype) for st in states]
                if self.rows[i] == 0:  # one entry per seed, in the parameter's own per-seed shape
                    parts = [t.reshape(p.shape[1:]) for t in parts]
                entry[k] = torch.stack(parts) if self.rows[i] == 0 else torch.cat(parts)
            for s, st in enumerate(states):
                step = st["state"][i]["step"].detach().clone().to(torch.float32)
                entry[f"step.{s}"] = step.to(p.device) if self._fused else step
            self.state[p] = entry
        self.together = False
        self._rejoin()  # equal counts: share the step tensors again (see :meth:`step`)
