"""Step several ``torch.optim.Adam`` optimizers with given gradients in one fused call.

``optimizer.step()`` spends about 0.15 ms of Python per call on a CPU, three times per SAC update,
around a fused kernel that takes a tenth of that. :func:`adam_step` hands the gradients of every
parameter of several fused Adams with the same settings to the fused kernel at once: the same
kernel and the same state tensors as their own ``step()`` would use, so parameters and state end
bit-identical to stepping each optimizer in turn. Where that cannot hold (an optimizer that is not
fused, settings that differ, or a parameter without state yet, i.e. the first step after creation
or a reset), each optimizer steps itself with its ``.grad`` set to the given gradients.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor

__all__ = ["adam_step"]

_SETTINGS = ("lr", "betas", "eps", "weight_decay")


def _fusable(optimizers: Sequence[torch.optim.Adam]) -> bool:
    groups = [g for opt in optimizers for g in opt.param_groups]
    first = groups[0]
    if any(not g.get("fused") or g.get("amsgrad") or g.get("maximize") or g.get("decoupled_weight_decay")
           or isinstance(g["lr"], Tensor) or any(g[k] != first[k] for k in _SETTINGS) for g in groups):
        return False
    params = [p for opt in optimizers for g in opt.param_groups for p in g["params"]]
    if any(p.device != params[0].device or p.dtype != params[0].dtype for p in params):
        return False
    return all(opt.state.get(p) for opt in optimizers for g in opt.param_groups for p in g["params"])


@torch.no_grad()
def adam_step(optimizers: Sequence[torch.optim.Adam], grads: Sequence[Sequence[Tensor]]) -> None:
    """One Adam step of each optimizer, ``grads[k]`` being the gradients of optimizer ``k``'s parameters
    in its parameter order (see the module docstring)."""
    params = [[p for g in opt.param_groups for p in g["params"]] for opt in optimizers]
    if not _fusable(optimizers):
        for opt, ps, gs in zip(optimizers, params, grads, strict=True):
            for p, grad in zip(ps, gs, strict=True):
                p.grad = grad
            opt.step()
            for p in ps:
                p.grad = None
        return
    flat = [p for ps in params for p in ps]
    states = [opt.state[p] for opt, ps in zip(optimizers, params, strict=True) for p in ps]
    steps = [st["step"] for st in states]
    group = optimizers[0].param_groups[0]
    torch._foreach_add_(steps, 1)
    torch._fused_adam_(flat, [g for gs in grads for g in gs], [st["exp_avg"] for st in states],
                       [st["exp_avg_sq"] for st in states], [], steps, amsgrad=False, lr=group["lr"],
                       beta1=group["betas"][0], beta2=group["betas"][1], weight_decay=group["weight_decay"],
                       eps=group["eps"], maximize=False, grad_scale=None, found_inf=None)
