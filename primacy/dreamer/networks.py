"""DreamerV2's networks (Hafner et al. 2021): image encoder and decoder, MLP heads, the
layer-normalised GRU cell, and the action distributions.

Layers are initialised as DreamerV2's Keras layers are (Glorot-uniform weights, zero
biases), and that initialiser is registered on each layer, so a reset draws its fresh
values from the same rule (``nn/init.py``).
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from primacy.nn.init import set_initialiser

__all__ = ["ConvDecoder", "ConvEncoder", "LayerNormGRUCell", "MLP", "OneHotDist", "TruncatedNormal", "glorot",
           "use_channels_last"]


def _glorot_values(module: nn.Module, generator: torch.Generator | None) -> dict[str, torch.Tensor]:
    """Glorot-uniform weight (Keras fans: receptive field × channels), zero bias."""
    w = module.weight
    if isinstance(module, FirstDeconv):  # counted as the 5×5 transposed convolution it is
        fan_in, fan_out = 25 * module.channels, 25 * module.in_features
    elif isinstance(module, nn.Linear):
        fan_in, fan_out = module.in_features, module.out_features
    else:  # Conv2d [out, in, k, k]; ConvTranspose2d [in, out, k, k]: Keras counts both the same way
        field = w[0, 0].numel()
        fan_in, fan_out = w.shape[1] * field, w.shape[0] * field
    bound = math.sqrt(6.0 / (fan_in + fan_out))
    dev = generator.device if generator is not None else w.device
    out = {"weight": (torch.rand(w.shape, generator=generator, device=dev, dtype=w.dtype) * 2 - 1) * bound}
    if getattr(module, "bias", None) is not None:
        out["bias"] = torch.zeros_like(module.bias, device=dev)
    return out


@torch.no_grad()
def glorot(module: nn.Module, generator: torch.Generator | None = None) -> nn.Module:
    """Initialise every Linear/Conv layer of ``module`` Glorot-uniform and register that rule for resets."""
    for m in module.modules():
        if isinstance(m, nn.Linear | nn.Conv2d | nn.ConvTranspose2d | FirstDeconv):
            for name, value in _glorot_values(m, generator).items():
                getattr(m, name).copy_(value)
            set_initialiser(m, _glorot_values)
    return module


class MLP(nn.Module):
    """``layers`` × (Linear, ELU) then a linear output (DreamerV2's heads: 4 × 400 ELU)."""

    def __init__(self, inp: int, out: int, layers: int, units: int):
        super().__init__()
        dims = [inp] + [units] * layers
        pairs = zip(dims, dims[1:], strict=False)
        self.hidden = nn.Sequential(*[m for a, b in pairs for m in (nn.Linear(a, b), nn.ELU())])
        self.out = nn.Linear(dims[-1], out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(self.hidden(x))


class ConvEncoder(nn.Module):
    """Four 4×4 stride-2 ELU convolutions, ``depth`` × 1, 2, 4, 8 channels: 64 → 31 → 14 → 6 → 2,
    flattened to ``32·depth`` features."""

    def __init__(self, channels: int, depth: int):
        super().__init__()
        widths = [channels, depth, 2 * depth, 4 * depth, 8 * depth]
        self.convs = nn.Sequential(*[m for a, b in zip(widths, widths[1:], strict=False)
                                     for m in (nn.Conv2d(a, b, 4, 2), nn.ELU())])
        self.out_dim = 32 * depth
        self.channels_last = False  # set by :func:`use_channels_last`

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        """``image [..., C, 64, 64]`` in [-0.5, 0.5] → ``[..., 32·depth]``."""
        lead = image.shape[:-3]
        x = image.reshape(-1, *image.shape[-3:])
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        return self.convs(x).reshape(*lead, -1)


class FirstDeconv(nn.Module):
    """The decoder's first 5×5 stride-2 transposed convolution applied to a 1×1 input, written as the
    matrix product it is: ``[N, in] @ [in, out·25]`` plus one bias per output channel. It gives the
    same values as ``ConvTranspose2d(in, out, 5, 2)`` on ``[N, in, 1, 1]`` at a fraction of its cost."""

    def __init__(self, in_features: int, channels: int):
        super().__init__()
        self.in_features, self.channels = in_features, channels
        self.out_features = channels * 25
        self.weight = nn.Parameter(torch.empty(self.out_features, in_features))
        self.bias = nn.Parameter(torch.zeros(channels))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = F.linear(x, self.weight).view(-1, self.channels, 5, 5)
        return y + self.bias.view(1, -1, 1, 1)


class ConvDecoder(nn.Module):
    """Features → Linear(32·depth) → 5×5 (the :class:`FirstDeconv`) → 13 → 30 → 64 (kernels 5, 6, 6,
    stride 2, ELU between): the mean of a unit-variance Gaussian over pixels."""

    def __init__(self, feat_dim: int, channels: int, depth: int):
        super().__init__()
        self.embed = nn.Linear(feat_dim, 32 * depth)
        self.first = FirstDeconv(32 * depth, 4 * depth)
        self.deconvs = nn.Sequential(nn.ELU(), nn.ConvTranspose2d(4 * depth, 2 * depth, 5, 2), nn.ELU(),
                                     nn.ConvTranspose2d(2 * depth, depth, 6, 2), nn.ELU(),
                                     nn.ConvTranspose2d(depth, channels, 6, 2))
        self.channels = channels

        self.channels_last = False

    def forward(self, feat: torch.Tensor) -> torch.Tensor:
        lead = feat.shape[:-1]
        x = self.first(self.embed(feat.reshape(-1, feat.shape[-1])))
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        return self.deconvs(x).reshape(*lead, self.channels, 64, 64)


def use_channels_last(module: nn.Module) -> nn.Module:
    """Channels-last convolutions (faster with cuDNN's tensor-core kernels): weights and activations."""
    for m in module.modules():
        if isinstance(m, ConvEncoder | ConvDecoder):
            m.to(memory_format=torch.channels_last)
            m.channels_last = True
    return module


class LayerNormGRUCell(nn.Module):
    """DreamerV2's GRU cell: one linear map of ``[input, state]`` to the three gates,
    layer-normalised; the update gate biased by −1 toward keeping the state."""

    def __init__(self, inp: int, size: int):
        super().__init__()
        self.linear = nn.Linear(inp + size, 3 * size)
        self.norm = nn.LayerNorm(3 * size, eps=1e-3)
        self.size = size

    def forward(self, x: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        parts = self.norm(self.linear(torch.cat([x, state], -1)))
        reset, cand, update = parts.split(self.size, -1)
        cand = torch.tanh(torch.sigmoid(reset) * cand)
        update = torch.sigmoid(update - 1.0)
        return update * cand + (1 - update) * state


class OneHotDist:
    """Categorical over the last axis with one-hot samples and straight-through gradients
    (the sample carries the gradient of the probabilities, DreamerV2 Sec. 2)."""

    def __init__(self, logits: torch.Tensor):
        self.logits = logits.float()
        self.log_probs = torch.log_softmax(self.logits, -1)
        self.probs = self.log_probs.exp()

    def sample(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """A one-hot sample with straight-through gradient: ``onehot + probs − sg(probs)``."""
        probs, k = self.probs.detach(), self.probs.shape[-1]
        dev = generator.device if generator is not None else probs.device
        u = torch.rand(probs.shape[:-1], generator=generator, device=dev).to(probs.device)
        idx = (probs.cumsum(-1) < u.unsqueeze(-1)).sum(-1).clamp_max(k - 1)  # inverse CDF (multinomial is slow)
        onehot = F.one_hot(idx, k).to(self.probs.dtype)
        return onehot + self.probs - self.probs.detach()

    def mode(self) -> torch.Tensor:
        onehot = F.one_hot(self.probs.argmax(-1), self.probs.shape[-1]).to(self.probs.dtype)
        return onehot + self.probs - self.probs.detach()

    def log_prob(self, onehot: torch.Tensor) -> torch.Tensor:
        return (onehot * self.log_probs).sum(-1)

    def entropy(self) -> torch.Tensor:
        return -(self.probs * self.log_probs).sum(-1)


_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


def _ndtr(x: torch.Tensor) -> torch.Tensor:
    return torch.special.ndtr(x)


class TruncatedNormal:
    """Normal(μ, σ) truncated to [−1, 1] per action dimension (DreamerV2's ``trunc_normal`` actor),
    with reparameterised samples by the inverse CDF; ``log_prob`` and ``entropy`` sum over actions."""

    def __init__(self, mean: torch.Tensor, std: torch.Tensor, low: float = -1.0, high: float = 1.0):
        self.mean, self.std, self.low, self.high = mean.float(), std.float(), low, high
        self.a = (low - self.mean) / self.std
        self.b = (high - self.mean) / self.std
        self.cdf_a, self.cdf_b = _ndtr(self.a), _ndtr(self.b)
        self.z = (self.cdf_b - self.cdf_a).clamp_min(1e-8)

    def sample(self, generator: torch.Generator | None = None) -> torch.Tensor:
        dev = generator.device if generator is not None else self.mean.device
        u = torch.rand(self.mean.shape, generator=generator, device=dev).to(self.mean.device)
        p = (self.cdf_a + u * self.z).clamp(1e-6, 1 - 1e-6)
        x = self.mean + self.std * torch.special.ndtri(p)
        eps = 1e-6
        return x.clamp(self.low + eps, self.high - eps)

    def mode(self) -> torch.Tensor:
        return self.mean.clamp(self.low, self.high)

    def log_prob(self, x: torch.Tensor) -> torch.Tensor:
        z = (x - self.mean) / self.std
        return (-0.5 * z.square() - _LOG_SQRT_2PI - self.std.log() - self.z.log()).sum(-1)

    def entropy(self) -> torch.Tensor:
        def pdf(t: torch.Tensor) -> torch.Tensor:
            return torch.exp(-0.5 * t.square() - _LOG_SQRT_2PI)

        ent = (_LOG_SQRT_2PI + 0.5 + self.std.log() + self.z.log()
               + (self.a * pdf(self.a) - self.b * pdf(self.b)) / (2 * self.z))
        return ent.sum(-1)
