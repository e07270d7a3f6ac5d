"""Layer initialisers the reset operator draws fresh parameters from.

:func:`fresh_parameters` gives new values for a module's *own* parameters
(``recurse=False``), drawn with a generator, in this order of precedence:

1. an initialiser registered on that module with :func:`set_initialiser` (a model that
   initialises a layer its own way says so once, and resets use the same rule);
2. the module's own ``sample_init(generator)`` method (``EnsembleLinear``, the dynamics
   model's log-variance bounds);
3. PyTorch's default initialiser of its type: ``Linear``/``Conv*``/``ConvTranspose*``
   (weight and bias ~ U(±1/sqrt(fan_in)), what ``kaiming_uniform_(a=√5)`` gives), ``GRU``/
   ``GRUCell``/``LSTM``/``LSTMCell``/``RNN`` (all ~ U(±1/sqrt(hidden_size))), ``LayerNorm``
   (weight 1, bias 0), ``Embedding`` (N(0, 1)).

Any other module with parameters raises :class:`NoInitialiser`: a reset never silently
skips a layer it was asked to reset.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch
from torch import nn

__all__ = ["Initialiser", "NoInitialiser", "fresh_parameters", "has_initialiser", "set_initialiser"]

Initialiser = Callable[[nn.Module, "torch.Generator | None"], dict[str, torch.Tensor]]

_ATTR = "_primacy_initialiser"


class NoInitialiser(ValueError):
    """A module with parameters that no initialiser knows how to re-draw."""


def set_initialiser(module: nn.Module, init: Initialiser) -> nn.Module:
    """Make resets of ``module`` draw from ``init(module, generator) -> {param name: tensor}``."""
    object.__setattr__(module, _ATTR, init)
    return module


def _draw_device(p: torch.Tensor, g: torch.Generator | None) -> torch.device:
    # Draw where the generator lives, so one seed gives the same values on any device.
    return g.device if g is not None else p.device


def _uniform(p: torch.Tensor, bound: float, g: torch.Generator | None) -> torch.Tensor:
    return torch.empty(p.shape, device=_draw_device(p, g), dtype=p.dtype).uniform_(-bound, bound, generator=g)


def _fan_in_uniform(m: nn.Module, g: torch.Generator | None) -> dict[str, torch.Tensor]:
    """Linear and convolutions: weight and bias ~ U(±1/sqrt(fan_in)), torch's default."""
    w = m.weight
    fan_in = w.shape[1] * math.prod(w.shape[2:]) if w.dim() > 1 else w.shape[0]
    bound = 1.0 / math.sqrt(fan_in) if fan_in > 0 else 0.0
    return {name: _uniform(p, bound, g) for name, p in m.named_parameters(recurse=False)}


def _recurrent(m: nn.Module, g: torch.Generator | None) -> dict[str, torch.Tensor]:
    bound = 1.0 / math.sqrt(m.hidden_size) if m.hidden_size > 0 else 0.0
    return {name: _uniform(p, bound, g) for name, p in m.named_parameters(recurse=False)}


def _layer_norm(m: nn.Module, g: torch.Generator | None) -> dict[str, torch.Tensor]:
    fill = {"weight": 1.0, "bias": 0.0}
    return {name: torch.full(p.shape, fill[name], dtype=p.dtype, device=_draw_device(p, g))
            for name, p in m.named_parameters(recurse=False)}


def _embedding(m: nn.Module, g: torch.Generator | None) -> dict[str, torch.Tensor]:
    w = m.weight
    return {"weight": torch.empty(w.shape, device=_draw_device(w, g), dtype=w.dtype).normal_(generator=g)}


DEFAULTS: dict[type, Initialiser] = {
    nn.Linear: _fan_in_uniform,
    nn.Bilinear: _fan_in_uniform,
    nn.Conv1d: _fan_in_uniform,
    nn.Conv2d: _fan_in_uniform,
    nn.Conv3d: _fan_in_uniform,
    nn.ConvTranspose1d: _fan_in_uniform,
    nn.ConvTranspose2d: _fan_in_uniform,
    nn.ConvTranspose3d: _fan_in_uniform,
    nn.GRU: _recurrent,
    nn.GRUCell: _recurrent,
    nn.LSTM: _recurrent,
    nn.LSTMCell: _recurrent,
    nn.RNN: _recurrent,
    nn.RNNCell: _recurrent,
    nn.LayerNorm: _layer_norm,
    nn.Embedding: _embedding,
}


def _initialiser(module: nn.Module) -> Initialiser | None:
    own = getattr(module, _ATTR, None)
    if own is not None:
        return own
    if callable(getattr(module, "sample_init", None)):
        return lambda m, g: m.sample_init(g)
    return next((fn for cls, fn in DEFAULTS.items() if type(module) is cls), None)


def has_initialiser(module: nn.Module) -> bool:
    return _initialiser(module) is not None


def fresh_parameters(module: nn.Module, generator: torch.Generator | None = None, torch_default: bool = False
                     ) -> dict[str, torch.Tensor]:
    """Fresh values for every parameter of ``module`` itself, on its parameters' device; with ``torch_default``
    from PyTorch's default initialiser of its type (3. above) whatever the module registers.

    Raises:
        NoInitialiser: ``module`` has parameters and no initialiser (of its type, with ``torch_default``).
    """
    init = next((fn for cls, fn in DEFAULTS.items() if type(module) is cls), None) if torch_default \
        else _initialiser(module)
    if init is None:
        raise NoInitialiser(f"cannot reset a {type(module).__name__}: no initialiser for it; give it "
                            "sample_init(generator) or register one with primacy.nn.init.set_initialiser")
    out = init(module, generator)
    params = dict(module.named_parameters(recurse=False))
    if set(out) != set(params):
        raise NoInitialiser(f"the initialiser of {type(module).__name__} gave {sorted(out)}, "
                            f"but it has parameters {sorted(params)}")
    return {k: v.to(params[k].device) for k, v in out.items()}
