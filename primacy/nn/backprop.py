"""Hand-written forward and backward passes of an :class:`EnsembleMLP` (issue 23, the small-network path).

At the sizes of a SAC agent on a small task (2×64 hidden units, batch 256) an update on a CPU
costs framework work, not arithmetic: autograd records each operation, runs its engine over the
recorded graph and accumulates into ``.grad``. :func:`forward` runs the network and keeps what
the backward pass needs on a :class:`Tape`; :func:`backward` then computes the gradients with the
kernels autograd itself calls (the same matmuls, the activations' own ``*_backward`` ops), in the
same precision, without recording anything. The gradients agree with autograd's to rounding
(``tests/nn/test_backprop.py``); the SAC update built on them is ``agents/sac.py``.

Precision follows :meth:`EnsembleMLP.mixed`: under bf16 the hidden layers' matmuls, activations
and gradients are bf16 (what autocast computes) and the output layer is fp32; weight gradients
are returned in the parameters' dtype.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn

from primacy.nn.ensemble import EnsembleMLP, activation_fn, uses_bf16

__all__ = ["Tape", "backward", "forward"]

LayerGrads = list[tuple[Tensor, Tensor]]


@dataclass
class Tape:
    """What :func:`forward` kept: each layer's input (in its matmul dtype), the activations' inputs or
    outputs (as their backward ops need), and the matmul dtype of the hidden layers (``None``: the
    parameters' own)."""

    inputs: list[Tensor]
    saved: list[Tensor]
    dtype: torch.dtype | None

    def rows(self, index: slice) -> Tape:
        """The tape of a slice of the batch axis (axis 1): backward through those rows only."""
        return Tape([t[:, index] for t in self.inputs], [t[:, index] for t in self.saved], self.dtype)


NARROW = 2
"""Products with at most this many result columns are computed transposed (see :func:`_mm`)."""


def _mm(a: Tensor, b: Tensor, bias: Tensor | None = None) -> Tensor:
    """``a @ b`` (``+ bias``) for batched ``[M, n, k] @ [M, k, p]``, in the layout the CPU's BLAS does fastest.

    On this project's 2-core CPU (MKL on AMD Zen 3) a product with one or two result columns, e.g. a
    critic's output layer, takes 40–50 µs as given and 9–20 µs transposed (``(bᵀ aᵀ)ᵀ``); an outer
    product (``k = 1``) takes 47 µs as a matmul and 7 µs as a broadcast multiply. Same sums, other order.
    """
    if b.shape[-1] <= NARROW:
        bt, at = b.transpose(1, 2), a.transpose(1, 2)
        out = torch.bmm(bt, at) if bias is None else torch.baddbmm(bias.transpose(1, 2), bt, at)
        return out.transpose(1, 2)
    if a.shape[-1] == 1 and bias is None:
        return a * b
    return torch.bmm(a, b) if bias is None else torch.baddbmm(bias, a, b)


def _cast(t: Tensor, dtype: torch.dtype | None) -> Tensor:
    return t if dtype is None or t.dtype == dtype else t.to(dtype)


def _activation_backward(act: nn.Module, grad: Tensor, saved: Tensor) -> Tensor:
    """The activation's gradient as autograd computes it (``saved``: its output, or its input for SiLU)."""
    if isinstance(act, nn.ReLU):
        return torch.ops.aten.threshold_backward(grad, saved, 0)
    if isinstance(act, nn.SiLU):
        return torch.ops.aten.silu_backward(grad, saved)
    if isinstance(act, nn.Tanh):
        return torch.ops.aten.tanh_backward(grad, saved)
    if isinstance(act, nn.ELU):
        return torch.ops.aten.elu_backward(grad, act.alpha, 1, 1, True, saved)
    raise TypeError(f"no backward pass written for {type(act).__name__}")


def forward(net: EnsembleMLP, x: Tensor, precision: str = "fp32") -> tuple[Tensor, Tape]:
    """``net.mixed(x, precision)`` for ``x [M, B, in]``, and the tape :func:`backward` needs.

    Returns the fp32 output ``[M, B, out]`` and the :class:`Tape`.
    """
    dtype = torch.bfloat16 if uses_bf16(precision, x.device) else None
    inputs, saved = [], []
    keep_input = isinstance(net.act, nn.SiLU)
    act = activation_fn(net.act)
    h = _cast(x, dtype)
    for layer in net.hidden:
        inputs.append(h)
        pre = _mm(h, _cast(layer.weight, dtype), _cast(layer.bias, dtype))
        h = act(pre)
        saved.append(pre if keep_input else h)
    h = h.float() if dtype is not None else h
    inputs.append(h)
    return _mm(h, net.head.weight, net.head.bias), Tape(inputs, saved, dtype)


def backward(net: EnsembleMLP, tape: Tape, grad: Tensor, weights: bool = True,
             input_cols: slice | None = None) -> tuple[LayerGrads | None, Tensor | None]:
    """Back-propagate ``grad`` (d loss / d output, ``[M, B, out]``) through the pass recorded on ``tape``.

    Args:
        net: the network :func:`forward` ran (its weights unchanged since).
        tape: what that forward pass kept.
        grad: the gradient of the loss with respect to the output.
        weights: whether to compute the parameters' gradients.
        input_cols: also return the gradient with respect to these columns of the input (``None``:
            no input gradient), e.g. the action columns of a critic's ``obs ‖ act`` input.

    Returns:
        ``[(d weight, d bias), ...]`` input to output (hidden layers, then the head; ``None``
        without ``weights``), and the input gradient ``[M, B, len(input_cols)]`` (or ``None``).
    """
    layers = [*net.hidden, net.head]
    grads: LayerGrads = []
    for i in range(len(layers) - 1, -1, -1):
        layer, h = layers[i], tape.inputs[i]
        if weights:
            gw, gb = _mm(h.transpose(1, 2), grad), grad.sum(1, keepdim=True)
            grads.append((gw.to(layer.weight.dtype).contiguous(), gb.to(layer.bias.dtype)))
        if i == 0:
            if input_cols is None:
                break
            w = _cast(layer.weight[:, input_cols], tape.dtype)
            return (grads[::-1] if weights else None), _mm(grad, w.transpose(1, 2)).float()
        w = layer.weight if i == len(layers) - 1 else _cast(layer.weight, tape.dtype)
        grad = _mm(grad, w.transpose(1, 2))
        grad = _activation_backward(net.act, _cast(grad, tape.dtype), tape.saved[i - 1])
    return (grads[::-1] if weights else None), None
