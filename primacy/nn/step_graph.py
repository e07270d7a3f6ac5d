"""CUDA-graph capture of a training step.

:class:`StepGraph` wraps a step ``fn(**inputs) -> {name: tensor}`` that reads and updates some
modules and optimizers. On CUDA it records ``fn`` once per input signature into a
``torch.cuda.CUDAGraph`` and afterwards replays it: a call copies its inputs into the graph's
static input tensors and launches every kernel of the step with one replay, with no allocation
and no host synchronisation. On any other device, or with ``enabled=False``, ``fn`` runs as is.

A graph holds raw addresses: of the parameters, of the optimizers' moments and step counts and
of its own gradients and intermediates. It also holds the step's Python-level choices (the
learning rates, which parameters require gradients). So before each replay the graph compares
a fingerprint of all of that with the one it was captured under. Anything that replaces a
tensor, which is what a reset with ``optimizer="fresh"`` and an optimizer's ``load_state_dict``
do, or changes a learning rate, makes the next call capture again. In-place writes (a module's
``load_state_dict``, a reset's copy of fresh weights) need no capture.

Capturing takes three steps. :func:`prime_adam` first creates the Adam state that is still
missing, equal to Adam's lazy initialisation. Creating that state inside a capture would record
its zero-fill and replay it on every call. Then ``fn`` runs twice on a side stream (PyTorch's
rule for warming up libraries before a capture); everything it changed is then put back in
place, the CUDA RNG state included, so the warm-up leaves no trace. Finally ``fn`` is recorded.
Adam must be fused (fused Adam ignores ``capturable`` but the capture check asks for it, so the
flag is set only while recording and optimizer state dicts keep ``capturable=False``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
from torch import Tensor, nn

__all__ = ["StepGraph", "prime_adam"]

Step = Callable[..., dict[str, Tensor]]
WARMUP_CALLS = 2
_GROUP_KEYS = ("lr", "betas", "eps", "weight_decay", "amsgrad", "maximize", "fused", "decoupled_weight_decay")


@torch.no_grad()
def prime_adam(optimizer: torch.optim.Optimizer) -> int:
    """Create the state of every parameter that has none yet, as Adam's first step would.

    The optimizer's own lazy initialisation makes it: one step with zero gradients on those
    parameters alone (the others get no gradient, so Adam skips them), with learning rate and
    weight decay 0, after which every new state tensor is zeroed. The result equals what the
    first real step would have created before updating. Gradients are as they were.
    Returns the number of parameters primed.
    """
    fresh = [p for g in optimizer.param_groups for p in g["params"] if not optimizer.state.get(p)]
    if not fresh:
        return 0
    grads = {p: p.grad for g in optimizer.param_groups for p in g["params"]}
    saved = [(g["lr"], g["weight_decay"]) for g in optimizer.param_groups]
    ids = {id(p) for p in fresh}
    for g in optimizer.param_groups:
        g["lr"], g["weight_decay"] = 0.0, 0.0
        for p in g["params"]:
            p.grad = torch.zeros_like(p) if id(p) in ids else None
    try:
        optimizer.step()
    finally:
        for g, (lr, wd) in zip(optimizer.param_groups, saved, strict=True):
            g["lr"], g["weight_decay"] = lr, wd
        for p, grad in grads.items():
            p.grad = grad
    for p in fresh:
        for v in optimizer.state[p].values():
            if torch.is_tensor(v):
                v.zero_()
    return len(fresh)


class StepGraph:
    """``fn`` replayed from a CUDA graph on CUDA, run as is elsewhere (see the module docstring).

    Args:
        fn: the step; it takes tensors as keyword arguments and returns a dict of tensors. It must
            not synchronise with the host (no ``.item()``, no branching on tensor values) and must
            keep its shapes fixed for fixed input shapes.
        modules: the modules whose parameters and buffers ``fn`` reads or updates.
        optimizers: the (fused Adam) optimizers ``fn`` steps.
        extra: other tensors ``fn`` updates in place (e.g. a temperature ``log_alpha``).
        enabled: False runs ``fn`` eagerly on every device.

    Each call returns fresh tensors (copies of the graph's outputs), so a later replay never
    overwrites a value the caller kept. ``captures`` counts the recordings made so far.
    """

    def __init__(self, fn: Step, modules: Sequence[nn.Module], optimizers: Sequence[torch.optim.Optimizer],
                 extra: Sequence[Tensor] = (), enabled: bool = True):
        self.fn, self.modules, self.optimizers, self.extra = fn, list(modules), list(optimizers), list(extra)
        self.enabled = enabled
        self.captures = 0
        self._graphs: dict[tuple, tuple[torch.cuda.CUDAGraph, dict[str, Tensor], dict[str, Tensor]]] = {}
        self._fingerprint: tuple | None = None
        self._pool: Any = None

    def __call__(self, **inputs: Tensor) -> dict[str, Tensor]:
        device = next(iter(inputs.values())).device if self.enabled else None
        if device is None or device.type != "cuda":
            return self.fn(**inputs)
        key = tuple((k, tuple(v.shape), v.dtype) for k, v in sorted(inputs.items()))
        fingerprint = self.fingerprint()
        if fingerprint != self._fingerprint:
            self._graphs.clear()
        if key not in self._graphs:
            self._graphs[key] = self._capture(inputs, device)
            self._fingerprint = self.fingerprint()  # priming may have created state
        graph, static_in, static_out = self._graphs[key]
        for k, v in inputs.items():
            static_in[k].copy_(v)
        graph.replay()
        return {k: v.clone() for k, v in static_out.items()}

    def state_tensors(self) -> list[Tensor]:
        """Every tensor the step may update: parameters, buffers, optimizer state and ``extra``."""
        out = [t for m in self.modules for t in (*m.parameters(), *m.buffers())]
        for opt in self.optimizers:
            out += [v for st in opt.state.values() for v in st.values() if torch.is_tensor(v)]
        return out + self.extra

    def fingerprint(self) -> tuple:
        """Addresses and Python-level settings a captured graph depends on (see the module docstring)."""
        params = [(t.data_ptr(), t.requires_grad) for m in self.modules for t in m.parameters()]
        states = [tuple((k, v.data_ptr()) for k, v in opt.state[p].items() if torch.is_tensor(v))
                  for opt in self.optimizers for g in opt.param_groups for p in g["params"] if p in opt.state]
        groups = [tuple(repr(g.get(k)) for k in _GROUP_KEYS) for opt in self.optimizers for g in opt.param_groups]
        buffers = [t.data_ptr() for m in self.modules for t in m.buffers()]
        return (tuple(params), tuple(states), tuple(groups), tuple(buffers),
                tuple((t.data_ptr(), t.requires_grad) for t in self.extra))

    def _capture(self, inputs: dict[str, Tensor], device: torch.device):
        for opt in self.optimizers:
            if not all(g.get("fused") for g in opt.param_groups):
                raise RuntimeError(f"a CUDA graph needs fused Adam; {type(opt).__name__} is not fused")
            prime_adam(opt)
        static_in = {k: v.clone() for k, v in inputs.items()}
        self._warm_up(static_in, device)
        for opt in self.optimizers:
            opt.zero_grad(set_to_none=True)
        graph = torch.cuda.CUDAGraph()
        if self._pool is None:
            self._pool = torch.cuda.graph_pool_handle()
        with _capturable(self.optimizers), torch.cuda.graph(graph, pool=self._pool):
            static_out = self.fn(**static_in)
        self.captures += 1
        return graph, static_in, static_out

    def _warm_up(self, static_in: dict[str, Tensor], device: torch.device) -> None:
        """Run ``fn`` on a side stream, then undo everything it changed, RNG state included."""
        state = self.state_tensors()
        with torch.no_grad():
            saved = [t.detach().clone() for t in state]
        rng = torch.cuda.get_rng_state(device)
        side = torch.cuda.Stream(device)
        side.wait_stream(torch.cuda.current_stream(device))
        with torch.cuda.stream(side):
            for _ in range(WARMUP_CALLS):
                self.fn(**static_in)
        torch.cuda.current_stream(device).wait_stream(side)
        if [t.data_ptr() for t in self.state_tensors()] != [t.data_ptr() for t in state]:
            raise RuntimeError("the step replaced a state tensor during the warm-up; it cannot be captured")
        with torch.no_grad():
            torch._foreach_copy_(state, saved)
        torch.cuda.set_rng_state(rng, device)


class _capturable:
    """Set ``capturable=True`` on every group while a graph records, then put the old values back."""

    def __init__(self, optimizers: Sequence[torch.optim.Optimizer]):
        self.groups = [g for opt in optimizers for g in opt.param_groups]

    def __enter__(self) -> None:
        self.old = [g.get("capturable", False) for g in self.groups]
        for g in self.groups:
            g["capturable"] = True

    def __exit__(self, *exc: object) -> None:
        for g, old in zip(self.groups, self.old, strict=True):
            g["capturable"] = old
