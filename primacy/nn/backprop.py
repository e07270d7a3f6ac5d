"""An :class:`EnsembleMLP` as one fused ``torch.autograd.Function`` (DESIGN.md, "Each loss is written once").

At the sizes of a SAC agent on a small task (2×64 hidden units, batch 256) a step on a CPU costs
framework work, not arithmetic: autograd records every matmul, bias and activation of the network,
then runs its engine over each of them. :class:`FusedMLP` records the whole network as one node instead.
Its forward pass keeps what the backward pass needs (each layer's input, the activations' inputs or
outputs); its backward pass computes the gradients with the kernels autograd itself calls (the
same matmuls, the activations' own ``*_backward`` ops), in the same precision. Everything around
the network (a loss, a policy's log-density) stays ordinary autograd, so a loss is written once and
its gradient comes from autograd; the gradients equal the module's own under autograd to rounding
(``tests/nn/test_backprop.py``).

Only the layers it knows are fused (:class:`~primacy.nn.ensemble.EnsembleLinear` and the activations
of :func:`~primacy.nn.ensemble.activation`); :func:`require_fusable` refuses any other network, in one
line naming the layer, rather than skip what it does not know.

Precision follows :meth:`EnsembleMLP.mixed`: under bf16 the hidden layers' matmuls, activations and
gradients are bf16 (what autocast computes) and the output layer is fp32; weight gradients are
returned in the parameters' dtype.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from primacy.nn.ensemble import EnsembleLinear, EnsembleMLP, activation_fn, uses_bf16

__all__ = ["FusedMLP", "UnfusableNetwork", "joined_input", "require_fusable"]

KNOWN_ACTIVATIONS = (nn.ReLU, nn.SiLU, nn.Tanh, nn.ELU)
NARROW = 2
"""Products with at most this many result columns are computed transposed (see :func:`_mm`)."""


class UnfusableNetwork(ValueError):
    """A network :class:`FusedMLP` cannot differentiate (a layer it does not know, or another forward pass)."""


@dataclass
class _Tape:
    """What the forward pass kept: each layer's input (in its matmul dtype), the activations' inputs
    or outputs (as their backward ops need), and the hidden layers' matmul dtype (``None``: the
    parameters' own)."""

    inputs: list[Tensor]
    saved: list[Tensor]
    dtype: torch.dtype | None

    def rows(self, index: slice) -> _Tape:
        """The tape of a slice of the batch axis (axis 1): backward through those rows only."""
        return _Tape([t[:, index] for t in self.inputs], [t[:, index] for t in self.saved], self.dtype)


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
    return torch.ops.aten.elu_backward(grad, act.alpha, 1, 1, True, saved)  # ELU: require_fusable knows no other


def _forward(params: Sequence[Tensor], act: nn.Module, x: Tensor, dtype: torch.dtype | None
             ) -> tuple[Tensor, _Tape]:
    """The network ``params = (w0, b0, …, head w, head b)`` on ``x [M, B, in]``: fp32 output and tape."""
    inputs, saved = [], []
    keep_input = isinstance(act, nn.SiLU)
    fn = activation_fn(act)
    h = _cast(x, dtype)
    for i in range(0, len(params) - 2, 2):
        inputs.append(h)
        pre = _mm(h, _cast(params[i], dtype), _cast(params[i + 1], dtype))
        h = fn(pre)
        saved.append(pre if keep_input else h)
    h = h.float() if dtype is not None else h
    inputs.append(h)
    return _mm(h, params[-2], params[-1]), _Tape(inputs, saved, dtype)


def _backward(params: Sequence[Tensor], act: nn.Module, tape: _Tape, grad: Tensor, weights: bool,
              input_cols: slice | None) -> tuple[list[Tensor | None], Tensor | None]:
    """Back-propagate ``grad`` (d loss / d output) through the pass on ``tape``: the parameters' gradients
    in ``params`` order (``None`` without ``weights``) and the gradient of the input's columns
    ``input_cols`` (``None`` without them)."""
    layers = len(params) // 2
    grads: list[Tensor | None] = [None] * len(params)
    for i in range(layers - 1, -1, -1):
        w, h = params[2 * i], tape.inputs[i]
        if weights:
            grads[2 * i] = _cast(_mm(h.transpose(1, 2), grad), w.dtype).contiguous()
            grads[2 * i + 1] = _cast(grad.sum(1, keepdim=True), w.dtype)
        if i == 0:
            if input_cols is None:
                return grads, None
            return grads, _mm(grad, _cast(w[:, input_cols], tape.dtype).transpose(1, 2)).float()
        grad = _mm(grad, (w if i == layers - 1 else _cast(w, tape.dtype)).transpose(1, 2))
        grad = _activation_backward(act, _cast(grad, tape.dtype), tape.saved[i - 1])
    return grads, None


def _layer_params(net: EnsembleMLP) -> list[Tensor]:
    """``(w0, b0, …, head w, head b)``: the parameters of ``net`` in the order the passes take them."""
    return [p for layer in [*net.hidden, net.head] for p in (layer.weight, layer.bias)]


class _Node(torch.autograd.Function):
    """The whole MLP as one autograd node (see :class:`FusedMLP`): inputs ``xs`` joined on the last axis
    (each to ``repeat`` consecutive members), outputs the rows ``split`` of the batch axis. The parameters
    are inputs of the node only where they take gradients (``weights``); else it reads the frozen views."""

    @staticmethod
    def forward(ctx, mlp: FusedMLP, dtype: torch.dtype | None, split: tuple[int, ...], repeat: int,
                weights: bool, *tensors: Tensor) -> Tensor | tuple[Tensor, ...]:
        n_xs = len(tensors) - len(mlp.params) if weights else len(tensors)
        xs = tensors[:n_xs]
        params = tensors[n_xs:] if weights else mlp.frozen
        out, tape = _forward(params, mlp.act, joined_input(xs, repeat), dtype)
        ctx.mlp, ctx.tape, ctx.split, ctx.repeat, ctx.n_xs = mlp, tape, split, repeat, n_xs
        ctx.starts = list(itertools.accumulate(split, initial=0))  # row offsets of the parts
        ctx.bounds = list(itertools.accumulate((x.shape[-1] for x in xs), initial=0))  # column offsets of the inputs
        ctx.save_for_backward(*params)  # an in-place change of a weight before backward is then an error
        ctx.set_materialize_grads(False)  # a part of the batch no loss uses gets None, and no backward
        return tuple(out.split(split, dim=1)) if len(split) > 1 else out

    @staticmethod
    def backward(ctx, *grad_parts: Tensor | None) -> tuple[Tensor | None, ...]:
        params, tape, n_xs, split = ctx.saved_tensors, ctx.tape, ctx.n_xs, ctx.split
        n_in = 5 + len(ctx.needs_input_grad[5:])
        used = [i for i, g in enumerate(grad_parts) if g is not None]
        if not used:
            return (None,) * n_in
        starts, bounds = ctx.starts, ctx.bounds
        first = grad_parts[used[0]]
        assert first is not None
        if len(used) == 1:  # one part of the batch: back-propagate its rows only
            grad = first
            if len(split) > 1:
                tape = tape.rows(slice(starts[used[0]], starts[used[0] + 1]))
        else:
            grad = torch.cat([g if g is not None else first.new_zeros(first.shape[0], n, first.shape[2])
                              for g, n in zip(grad_parts, split, strict=True)], 1)
        want_x = ctx.needs_input_grad[5:5 + n_xs]
        wanted = [i for i, want in enumerate(want_x) if want]
        cols = slice(bounds[wanted[0]], bounds[wanted[-1] + 1]) if wanted else None  # only the columns asked for
        grads, grad_x = _backward(params, ctx.mlp.act, tape, grad, any(ctx.needs_input_grad[5 + n_xs:]), cols)
        x_grads: list[Tensor | None] = [None] * n_xs
        if grad_x is not None and cols is not None:
            if ctx.repeat > 1:  # each input went to `repeat` members: their gradients add up
                grad_x = grad_x.view(-1, ctx.repeat, *grad_x.shape[1:]).sum(1)
            if len(used) == 1 and len(split) > 1:  # the input's other rows get zeros
                full = grad_x.new_zeros(grad_x.shape[0], starts[-1], grad_x.shape[2])
                full[:, starts[used[0]]:starts[used[0] + 1]] = grad_x
                grad_x = full
            for i in wanted:
                x_grads[i] = grad_x if len(wanted) == n_xs == 1 else \
                    grad_x[..., bounds[i] - cols.start:bounds[i + 1] - cols.start]
        return (None, None, None, None, None, *x_grads, *(grads if n_in > 5 + n_xs else ()))


def joined_input(xs: Sequence[Tensor], repeat: int = 1) -> Tensor:
    """``xs`` joined on the last axis, each row-batch of the member axis given to ``repeat`` members."""
    x = xs[0] if len(xs) == 1 else torch.cat(list(xs), -1)
    if repeat == 1:
        return x
    m, b, d = x.shape
    return x.unsqueeze(1).expand(m, repeat, b, d).reshape(m * repeat, b, d)


class FusedMLP:
    """An :class:`EnsembleMLP`'s ``mixed`` forward pass, differentiable as one fused autograd node.

    Building it checks the network (:func:`require_fusable`): a network it cannot differentiate is
    refused here, in one line naming the layer, never skipped later. The network's parameters are
    held, not copied (training steps them in place; they must not be replaced).

    Args:
        net: the network.
        name: its name in messages (e.g. ``agent.critic``).

    Example:
        >>> net = EnsembleMLP(2, 3, [8], 1, init="uniform")
        >>> FusedMLP(net, "net")(torch.zeros(2, 5, 3)).shape
        torch.Size([2, 5, 1])
    """

    def __init__(self, net: EnsembleMLP, name: str):
        require_fusable(net, name)
        self.net, self.act = net, net.act
        self.params = _layer_params(net)
        self.frozen = [p.detach() for p in self.params]  # the same storage: they see every in-place step

    def __call__(self, *xs: Tensor, precision: str = "fp32", weights: bool = True,
                 split: Sequence[int] | None = None, repeat: int = 1) -> Tensor | tuple[Tensor, ...]:
        """``net.mixed(x, precision)`` for ``x`` = ``xs`` joined on the last axis (``[M / repeat, B, in]``).

        Args:
            xs: the input ``[M, B, in]``, or parts of it along the last axis (e.g. ``obs``, ``act``), each
                differentiable on its own.
            precision: as :meth:`EnsembleMLP.mixed` (bf16 hidden layers, an fp32 output layer).
            weights: ``False``: gradients pass to the inputs only, never to the parameters (e.g. the
                action gradient of an actor loss through the critics).
            split: return the output cut into these row counts of the batch axis; a part that no loss
                uses costs nothing in the backward pass.
            repeat: each member-row of the input feeds ``repeat`` consecutive members (the twin critics
                of one seed: ``repeat=2`` on ``[S, B, in]``).

        Returns:
            The fp32 output ``[M, B, out]``, or the tuple of its parts with ``split``. Where nothing needs
            a gradient (``torch.no_grad()``, or nothing requiring one) no autograd node is recorded.
        """
        dtype = torch.bfloat16 if uses_bf16(precision, xs[0].device) else None
        parts = (xs[0].shape[1],) if split is None else tuple(split)
        if torch.is_grad_enabled() and ((weights and self.params[0].requires_grad)
                                        or any(x.requires_grad for x in xs)):
            out = _Node.apply(self, dtype, parts, repeat, weights, *xs, *(self.params if weights else ()))
            return out if split is None or len(parts) > 1 else (out,)
        out = _forward(self.params, self.act, joined_input(xs, repeat), dtype)[0]
        return out if split is None else tuple(out.split(parts, dim=1))


def require_fusable(net: nn.Module, name: str) -> None:
    """Raise :class:`UnfusableNetwork`, one line naming the layer, unless :class:`FusedMLP` computes ``net``'s
    own forward pass: an :class:`EnsembleMLP` of ``EnsembleLinear`` layers and a known activation, whose
    ``mixed`` output (on an input drawn from a private generator) the fused pass reproduces."""
    if not isinstance(net, EnsembleMLP):
        raise UnfusableNetwork(f"{name}: the fused MLP path differentiates an EnsembleMLP, not a {type(net).__name__}")
    for method in ("forward", "features", "mixed"):
        if getattr(type(net), method) is not getattr(EnsembleMLP, method):
            raise UnfusableNetwork(f"{name}: {type(net).__name__} overrides {method}(), which the fused MLP path "
                                   "does not differentiate")
    for layer_name, module in net.named_modules():
        known = (module is net or module is net.hidden
                 or (module is net.act and type(module) in KNOWN_ACTIVATIONS)
                 or (type(module) is EnsembleLinear and (layer_name == "head" or layer_name.startswith("hidden."))))
        if not known:
            raise UnfusableNetwork(f"{name}: the fused MLP path cannot differentiate layer {layer_name!r} "
                                   f"({type(module).__name__})")
    params = _layer_params(net)
    w = params[0]
    x = torch.randn(net.members, 3, w.shape[1], generator=torch.Generator().manual_seed(0))
    x = x.to(device=w.device, dtype=w.dtype)
    with torch.no_grad():
        same = torch.allclose(_forward(params, net.act, x, None)[0], net.mixed(x, "fp32"), rtol=1e-4, atol=1e-5)
    if not same:
        raise UnfusableNetwork(f"{name}: its forward pass computes something the fused MLP path does not "
                               "(an edited EnsembleMLP.forward?)")
