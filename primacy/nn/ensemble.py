"""Networks with a leading member axis: one module holds M independent copies.

Every multi-copy network in primacy (the dynamics ensemble, the twin critics) is built
from :class:`EnsembleLinear`, whose weight has shape ``[M, in, out]``, so a forward pass
is one batched matmul and never a Python loop over members (DESIGN.md, "Vectorised by
construction").
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from enum import Enum

import torch
from torch import nn

__all__ = ["PRECISION_HELP", "Activation", "EnsembleLinear", "EnsembleMLP", "Init", "Precision", "activation",
           "AUTO_DEFAULT", "activation_fn", "autocast",
           "fast_bf16", "init_block_", "precision_note", "resolve_precision", "uses_bf16"]


class Activation(str, Enum):
    relu = "relu"
    swish = "swish"
    silu = "silu"
    tanh = "tanh"
    elu = "elu"


class Init(str, Enum):
    trunc_normal = "trunc_normal"  # official MBPO: N(0, 1/(2·sqrt(in))²) truncated at 2 std, zero bias
    uniform = "uniform"  # PyTorch's nn.Linear default: U(±1/sqrt(in))


class Precision(str, Enum):
    auto = "auto"  # bf16 where the device has fast bf16 matmuls (fast_bf16), else fp32
    fp32 = "fp32"
    bf16 = "bf16"


PRECISION_HELP = "matmul precision: fp32 | bf16 (autocast) | auto (bf16 on Ampere+ GPUs, CPUs with AMX or AVX512-BF16)"
AUTO_DEFAULT = "; default auto where the paper ran fp32 (bf16 parity: README, Speed); a new run pins what auto gives"


@functools.cache
def fast_bf16(device_type: str) -> bool:
    """Whether a device type has fast bf16 matmuls: a CUDA GPU with bf16 tensor cores (Ampere and
    later), or a CPU with AMX or AVX512-BF16 (on a 2-core Xeon with AMX: the 7×4×400 model step
    2.1× the fp32 rate, the 3×256 SAC update 1.2–1.35×; networks as small as 2×64 run slower in bf16)."""
    if device_type == "cuda":  # bf16 tensor cores: compute capability 8.0 (Ampere) and later; older GPUs
        # emulate bf16, which torch.cuda.is_bf16_supported() counts by default
        return torch.cuda.is_available() and torch.cuda.get_device_capability()[0] >= 8
    if device_type == "cpu":
        flags = ("_is_amx_tile_supported", "_is_avx512_bf16_supported")
        return any(getattr(torch.cpu, name, lambda: False)() for name in flags)
    return False


def uses_bf16(precision: Precision | str, device: torch.device) -> bool:
    """Whether ``precision`` means bf16 matmuls on ``device`` (``bf16``, or ``auto`` where :func:`fast_bf16`
    holds). Two string comparisons: it runs at every autocast of the hot paths."""
    return precision == Precision.bf16 or (precision == Precision.auto and fast_bf16(device.type))


def resolve_precision(precision: Precision | str, device: torch.device) -> Precision:
    """``auto`` → ``bf16`` where :func:`fast_bf16` holds for ``device``, else ``fp32``; others as given."""
    return Precision.bf16 if uses_bf16(Precision(precision), device) else Precision.fp32


def precision_note(precisions: dict[str, Precision | str], device: torch.device) -> str:
    """``matmul precision: agent bf16 (auto), model fp32`` for the run's notes."""
    parts = [f"{name} {resolve_precision(p, device).value}" + (" (auto)" if Precision(p) is Precision.auto else "")
             for name, p in precisions.items()]
    return "matmul precision: " + ", ".join(parts)


def autocast(device: torch.device, precision: str) -> torch.autocast:
    """A context that runs matmuls in bf16 when ``precision`` is (or resolves to) ``bf16``.

    Parameters, optimizer states and losses stay fp32; only the layers' matmuls drop to
    bf16 (on CPUs with AVX512-BF16/AMX and on GPUs this is ~1.5-2x faster for these sizes).
    Without autocast's weight cache: every region here uses each weight once, and a cache
    that outlives a region would break a CUDA-graph capture (``nn/step_graph.py``).
    """
    return torch.autocast(device_type=device.type, dtype=torch.bfloat16, enabled=uses_bf16(precision, device),
                          cache_enabled=False)


def activation(name: str) -> nn.Module:
    """The activation module for ``name`` (``relu``, ``swish``/``silu``, ``tanh``, ``elu``)."""
    table = {"relu": nn.ReLU, "swish": nn.SiLU, "silu": nn.SiLU, "tanh": nn.Tanh, "elu": nn.ELU}
    name = getattr(name, "value", name)
    if name not in table:
        raise ValueError(f"unknown activation {name!r}; choose one of {sorted(table)}")
    return table[name]()


def activation_fn(act: nn.Module):
    """The function an activation module of :func:`activation` applies (the module itself if unknown)."""
    if isinstance(act, nn.ReLU):
        return torch.relu
    if isinstance(act, nn.ELU):
        return functools.partial(nn.functional.elu, alpha=act.alpha)
    return {nn.SiLU: nn.functional.silu, nn.Tanh: torch.tanh}.get(type(act), act)


class EnsembleLinear(nn.Module):
    """``M`` independent affine maps applied with one batched matmul.

    Args:
        members: number of members ``M``.
        in_features: input width.
        out_features: output width.
        init: ``"trunc_normal"`` (official MBPO: weights ~ N(0, 1/(2·sqrt(in))²) truncated
            at two standard deviations, zero bias) or ``"uniform"`` (PyTorch's ``nn.Linear``
            default: weights and bias ~ U(±1/sqrt(in))).

    Shapes:
        ``weight`` is ``[M, in, out]`` and ``bias`` ``[M, 1, out]``; ``forward`` maps
        ``[M, B, in]`` to ``[M, B, out]``. Passing ``members`` (a long tensor of ``E``
        indices) uses only those members: ``[E, B, in]`` → ``[E, B, out]``.

    Example:
        >>> layer = EnsembleLinear(7, 5, 3)
        >>> layer(torch.zeros(7, 10, 5)).shape
        torch.Size([7, 10, 3])
    """

    def __init__(self, members: int, in_features: int, out_features: int, init: str = "trunc_normal"):
        super().__init__()
        if init not in ("trunc_normal", "uniform"):
            raise ValueError(f"unknown init {init!r}; choose 'trunc_normal' or 'uniform'")
        init = str(getattr(init, "value", init))
        self.members, self.in_features, self.out_features, self.init = members, in_features, out_features, init
        self.weight = nn.Parameter(torch.empty(members, in_features, out_features))
        self.bias = nn.Parameter(torch.empty(members, 1, out_features))
        self.reset_parameters()

    def sample_init(self, generator: torch.Generator | None = None, members: int | None = None,
                    uniform: bool = False) -> dict[str, torch.Tensor]:
        """Fresh parameters drawn from this layer's initialiser, for all members (or for ``members`` of them:
        one seed's block of a seed-axis network, drawn as that seed's own network would draw them);
        ``uniform``: from PyTorch's default for a linear layer instead, U(±1/sqrt(in)) for weight and bias.

        Returns:
            ``{"weight": [M, in, out], "bias": [M, 1, out]}`` on the layer's device and dtype.
            The layer itself is not modified.
        """
        w = self.weight
        m = self.members if members is None else members
        shape_w, shape_b = (m, *w.shape[1:]), (m, *self.bias.shape[1:])
        # Draw on the CPU when the generator lives there, so a seed gives the same values
        # whatever the device.
        dev = generator.device if generator is not None else w.device
        if self.init == "trunc_normal" and not uniform:
            std = 1.0 / (2.0 * math.sqrt(self.in_features))
            weight = torch.empty(shape_w, device=dev, dtype=w.dtype)
            nn.init.trunc_normal_(weight, std=std, a=-2 * std, b=2 * std, generator=generator)
            bias = torch.zeros(shape_b, device=dev, dtype=w.dtype)
        else:
            bound = 1.0 / math.sqrt(self.in_features)
            weight = torch.empty(shape_w, device=dev, dtype=w.dtype).uniform_(-bound, bound, generator=generator)
            bias = torch.empty(shape_b, device=dev, dtype=w.dtype).uniform_(-bound, bound, generator=generator)
        return {"weight": weight.to(w.device), "bias": bias.to(w.device)}

    @torch.no_grad()
    def reset_parameters(self, generator: torch.Generator | None = None) -> None:
        """Re-initialise every member in place from :meth:`sample_init`."""
        fresh = self.sample_init(generator)
        self.weight.copy_(fresh["weight"])
        self.bias.copy_(fresh["bias"])

    def forward(self, x: torch.Tensor, members: torch.Tensor | None = None) -> torch.Tensor:
        if members is None:
            return torch.baddbmm(self.bias, x, self.weight)
        return torch.baddbmm(self.bias[members], x, self.weight[members])

    def extra_repr(self) -> str:
        return f"members={self.members}, in={self.in_features}, out={self.out_features}, init={self.init}"


class EnsembleMLP(nn.Module):
    """An MLP with a member axis: ``hidden`` layers then a linear ``head``.

    Args:
        members: number of members ``M``.
        in_features: input width.
        hidden: widths of the hidden layers, e.g. ``(400, 400, 400, 400)``.
        out_features: output width.
        act: activation name (see :func:`activation`).
        init: initialiser of every layer (see :class:`EnsembleLinear`).

    The layers are named ``hidden.0`` … ``hidden.{H-1}`` and ``head``. :meth:`reset_layers`
    lists the hidden layers in input-to-output order: they are what ``ResetSpec(layers=
    "last:2")`` counts (the paper's "last 2 hidden layers").

    Shapes:
        ``[M, B, in]`` → ``[M, B, out]``; with ``members`` (``E`` indices), ``[E, B, in]`` →
        ``[E, B, out]``. A 2-D input ``[B, in]`` is broadcast to every member.
    """

    def __init__(
        self,
        members: int,
        in_features: int,
        hidden: Sequence[int],
        out_features: int,
        act: str = "relu",
        init: str = "trunc_normal",
    ):
        super().__init__()
        self.members = members
        widths = [in_features, *hidden]
        self.hidden = nn.ModuleList(
            EnsembleLinear(members, a, b, init=init) for a, b in zip(widths[:-1], widths[1:], strict=True)
        )
        self.head = EnsembleLinear(members, widths[-1], out_features, init=init)
        self.act = activation(act)

    @property
    def _act_fn(self):
        """The activation as a function: a module call costs ~20 µs of Python, the function ~3."""
        return activation_fn(self.act)

    def reset_layers(self) -> list[tuple[str, EnsembleLinear]]:
        """The hidden layers, input to output, with their names (the head is not listed)."""
        return [(f"hidden.{i}", layer) for i, layer in enumerate(self.hidden)]

    def features(self, x: torch.Tensor, members: torch.Tensor | None = None) -> torch.Tensor:
        """Activations of the last hidden layer, ``[M or E, B, hidden[-1]]``."""
        if x.dim() == 2:
            m = self.members if members is None else members.numel()
            x = x.unsqueeze(0).expand(m, *x.shape)
        act = self._act_fn
        for layer in self.hidden:
            x = act(layer(x, members))
        return x

    def forward(self, x: torch.Tensor, members: torch.Tensor | None = None) -> torch.Tensor:
        return self.head(self.features(x, members), members)

    def mixed(self, x: torch.Tensor, precision: str, members: torch.Tensor | None = None) -> torch.Tensor:
        """``forward`` with the hidden layers' matmuls in ``precision`` (bf16 autocast where it means
        bf16) and the output layer in fp32: an fp32 output, and in fp32 the same as ``forward``.

        In bf16 an output of that precision is too coarse: the paper's 7 × 4×400 dynamics model fit
        Hopper 4–14% worse with its head in bf16 (``benchmarks/bf16_model_parity.py``), and a Q-value
        near 200 is rounded to steps of 1 (README, Speed)."""
        if not uses_bf16(precision, x.device):  # fp32: no autocast region to enter (it costs more than a layer here)
            return self.head(self.features(x, members), members)
        with autocast(x.device, precision):
            h = self.features(x, members)
        return self.head(h.float(), members)


@torch.no_grad()
def init_block_(net: EnsembleMLP, s: int, rows: int, generator: torch.Generator | None = None) -> None:
    """Re-draw block ``s`` (members ``s·rows … s·rows + rows − 1``) of ``net`` from its layers' initialiser,
    in the order an ``EnsembleMLP`` of ``rows`` members draws at construction: what one seed's own
    network would start from (``generator`` or the global RNG)."""
    for layer in [*net.hidden, net.head]:
        fresh = layer.sample_init(generator, rows)
        layer.weight[s * rows: (s + 1) * rows] = fresh["weight"]
        layer.bias[s * rows: (s + 1) * rows] = fresh["bias"]
