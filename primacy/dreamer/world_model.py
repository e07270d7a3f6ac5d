"""DreamerV2's world model: encoder, RSSM, decoder, reward and discount heads, and its loss.

The loss (DreamerV2 Eq. 2; the paper's Appendix B) is, averaged over the batch of
sequences: image reconstruction ``½‖x − x̂‖²`` (a unit-variance Gaussian), reward
``½(r − r̂)²``, the discount head's cross-entropy against ``γ·(1 − terminal)`` (scaled by
``discount_scale``), and the balanced KL between posterior and prior (``kl_scale``).
"""

from __future__ import annotations

import contextlib

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from primacy.dreamer.config import WorldModelConfig
from primacy.dreamer.networks import MLP, ConvDecoder, ConvEncoder, OneHotDist, glorot
from primacy.dreamer.rssm import RSSM, State, kl_balanced
from primacy.nn.ensemble import Precision, uses_bf16

__all__ = ["WorldModel", "autocast", "clip_decay_step", "make_adam", "preprocess"]


def autocast(precision: Precision, device: torch.device):
    """bf16 autocast when ``precision`` means bf16 on ``device`` (``uses_bf16``), else nothing."""
    if uses_bf16(precision, device):
        return torch.autocast(device.type, dtype=torch.bfloat16)
    return contextlib.nullcontext()


def make_adam(params, lr: float, eps: float) -> torch.optim.Adam:
    return torch.optim.Adam(params, lr=lr, eps=eps)


@torch.no_grad()
def clip_decay_step(optimizer: torch.optim.Optimizer, clip: float, weight_decay: float) -> torch.Tensor:
    """DreamerV2's optimiser step: clip the gradient norm, decay every parameter (``p *= 1 − wd``, before
    the update, as its ``Optimizer`` does), then Adam. Returns the norm before clipping."""
    params = [p for group in optimizer.param_groups for p in group["params"]]
    norm = torch.nn.utils.clip_grad_norm_(params, clip)
    if weight_decay > 0:
        torch._foreach_mul_(params, 1.0 - weight_decay)
    optimizer.step()
    return norm


def preprocess(batch: dict[str, np.ndarray], device: torch.device, discount: float,
               reward_transform: str = "identity") -> dict[str, torch.Tensor]:
    """Replay arrays → tensors: images to [−0.5, 0.5] floats; with ``is_terminal``, the discount
    target ``γ(1 − terminal)``; rewards squashed by ``tanh`` when asked (DreamerV2 Atari)."""
    out = {k: torch.as_tensor(v, device=device) for k, v in batch.items()}
    obs = out["obs"]
    out["obs"] = obs.float() / 255.0 - 0.5 if obs.dtype == torch.uint8 else obs.float()
    if "is_terminal" in out:
        out["discount"] = discount * (1.0 - out["is_terminal"])
    if "reward" in out and reward_transform == "tanh":
        out["reward"] = torch.tanh(out["reward"])
    return out


class WorldModel(nn.Module):
    """Encoder → RSSM → decoder and heads.

    Args:
        obs_shape: ``(C, 64, 64)`` for images, ``(D,)`` for state vectors.
        act_dim: action width (one-hot width for discrete actions).
        cfg: the ``model.*`` settings.
    """

    def __init__(self, obs_shape: tuple[int, ...], act_dim: int, cfg: WorldModelConfig):
        super().__init__()
        self.cfg = cfg
        self.pixels = len(obs_shape) == 3
        if self.pixels:
            self.encoder = ConvEncoder(obs_shape[0], cfg.depth)
            embed = self.encoder.out_dim
            self.decoder = ConvDecoder(cfg.feat_dim, obs_shape[0], cfg.depth)
        else:
            embed = cfg.mlp_units
            self.encoder = MLP(obs_shape[0], embed, cfg.mlp_layers, cfg.mlp_units)
            self.decoder = MLP(cfg.feat_dim, obs_shape[0], cfg.mlp_layers, cfg.mlp_units)
        self.rssm = RSSM(embed, act_dim, cfg)
        self.reward = MLP(cfg.feat_dim, 1, cfg.mlp_layers, cfg.mlp_units)
        self.discount = MLP(cfg.feat_dim, 1, cfg.mlp_layers, cfg.mlp_units) if cfg.discount_head else None
        glorot(self)

    @property
    def transition_predictor(self) -> nn.Module:
        return self.rssm.transition_predictor

    def loss(self, data: dict[str, torch.Tensor], generator: torch.Generator | None = None
             ) -> tuple[torch.Tensor, State, dict[str, torch.Tensor]]:
        """The world-model loss of a batch ``[B, T, ...]``; also the posteriors (for imagination)."""
        cfg = self.cfg
        embed = self.encoder(data["obs"])
        post, prior_logits = self.rssm.observe(embed, data["action"], data["is_first"], generator=generator)
        feat = post.feat
        recon = self.decoder(feat)
        dims = tuple(range(2, recon.dim()))
        image = 0.5 * (recon.float() - data["obs"]).square().sum(dims).mean()
        reward = 0.5 * (self.reward(feat).squeeze(-1).float() - data["reward"]).square().mean()
        kl_loss, kl = kl_balanced(post.logits, prior_logits, cfg.kl_balance, cfg.kl_free)
        loss = image + reward + cfg.kl_scale * kl_loss
        metrics = {"model_loss": loss, "image_loss": image, "reward_loss": reward, "kl": kl}
        if self.discount is not None:
            disc = F.binary_cross_entropy_with_logits(self.discount(feat).squeeze(-1).float(), data["discount"])
            loss = loss + cfg.discount_scale * disc
            metrics["discount_loss"] = disc
            metrics["model_loss"] = loss
        metrics.update(post_entropy=OneHotDist(post.logits).entropy().sum(-1).mean(),
                       prior_entropy=OneHotDist(prior_logits).entropy().sum(-1).mean())
        return loss, post, {k: v.detach() for k, v in metrics.items()}

