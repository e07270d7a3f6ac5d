"""``primacy bench --only eager``: plain-PyTorch baselines, the same work written the obvious way.

The issue's speed targets were set against "torch eager" on a reference machine
(REFERENCE.md §5). Running these baselines beside the tuned code on the *same* machine
gives a speed-up that does not depend on how fast that machine is today:

- SAC: actor and two separate critic ``nn.Sequential`` stacks, default (unfused) Adam, a
  Python loop for the Polyak update, no denormal flushing;
- ensemble: a ``[M, in, out]`` weight per layer with ``torch.bmm``, default Adam and the
  weight-decay term added to the loss through autograd.

:func:`print_eager` times each beside the tuned fp32 step, alternately (:func:`~primacy.bench.common.rates`).
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Callable

import torch
import torch.nn.functional as F
from torch import nn

from primacy.bench.common import ACT, BATCH, OBS, rates
from primacy.bench.model import model_step
from primacy.bench.sac import sac_step

__all__ = ["SMALL_DIMS", "eager_model_step", "eager_sac_update", "print_eager"]

SMALL_DIMS = (4, 1)
"""InvertedPendulum-v5's observation and action widths: the small-network row of the eager benchmark."""


def _mlp(i: int, o: int, hidden: int = 256, layers: int = 3) -> nn.Sequential:
    mods: list[nn.Module] = []
    for _ in range(layers):
        mods += [nn.Linear(i, hidden), nn.ReLU()]
        i = hidden
    return nn.Sequential(*mods, nn.Linear(i, o))


def eager_sac_update(obs_dim: int, act_dim: int, batch: int, device: torch.device, hidden: int = 256,
                     layers: int = 3) -> Callable[[], None]:
    """A closure doing one plain SAC update per call (critics, actor, temperature, targets)."""
    actor, q1, q2 = (_mlp(obs_dim, 2 * act_dim, hidden, layers).to(device),
                     _mlp(obs_dim + act_dim, 1, hidden, layers).to(device),
                     _mlp(obs_dim + act_dim, 1, hidden, layers).to(device))
    t1, t2 = copy.deepcopy(q1), copy.deepcopy(q2)
    log_alpha = torch.zeros(1, device=device, requires_grad=True)
    opt_a = torch.optim.Adam(actor.parameters(), 3e-4)
    opt_q = torch.optim.Adam([*q1.parameters(), *q2.parameters()], 3e-4)
    opt_t = torch.optim.Adam([log_alpha], 3e-4)
    o, o2 = torch.randn(batch, obs_dim, device=device), torch.randn(batch, obs_dim, device=device)
    a, r, d = torch.rand(batch, act_dim, device=device) * 2 - 1, torch.randn(batch, device=device), torch.zeros(
        batch, device=device)

    def pi(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mu, log_std = actor(x).chunk(2, -1)
        log_std = log_std.clamp(-20, 2)
        u = mu + log_std.exp() * torch.randn_like(mu)
        logp = (-0.5 * ((u - mu) / log_std.exp()) ** 2 - log_std - 0.9189).sum(-1)
        return torch.tanh(u), logp - (2 * (0.6931 - u - F.softplus(-2 * u))).sum(-1)

    def update() -> None:
        with torch.no_grad():
            a2, lp2 = pi(o2)
            x2 = torch.cat([o2, a2], -1)
            y = r + 0.99 * (1 - d) * (torch.min(t1(x2), t2(x2)).squeeze(-1) - log_alpha.exp() * lp2)
        x = torch.cat([o, a], -1)
        loss_q = F.mse_loss(q1(x).squeeze(-1), y) + F.mse_loss(q2(x).squeeze(-1), y)
        opt_q.zero_grad()
        loss_q.backward()
        opt_q.step()
        an, lp = pi(o)
        xn = torch.cat([o, an], -1)
        loss_a = (log_alpha.exp().detach() * lp - torch.min(q1(xn), q2(xn)).squeeze(-1)).mean()
        opt_a.zero_grad()
        loss_a.backward()
        opt_a.step()
        loss_t = -(log_alpha * (lp.detach() - act_dim)).mean()
        opt_t.zero_grad()
        loss_t.backward()
        opt_t.step()
        with torch.no_grad():
            for p, tp in zip([*q1.parameters(), *q2.parameters()], [*t1.parameters(), *t2.parameters()],
                             strict=True):
                tp.mul_(0.995).add_(0.005 * p)

    return update


def eager_model_step(obs_dim: int, act_dim: int, width: int, act: str, members: int, batch: int,
                     device: torch.device) -> Callable[[], None]:
    """A closure doing one plain Gaussian-NLL training step of a ``members``-wide bmm ensemble."""
    sizes = [obs_dim + act_dim, width, width, width, width, 2 * (obs_dim + 1)]
    ws = [(torch.randn(members, i, o, device=device) / i**0.5).requires_grad_() for i, o in itertools.pairwise(sizes)]
    bs = [torch.zeros(members, 1, o, device=device, requires_grad=True) for o in sizes[1:]]
    opt = torch.optim.Adam([*ws, *bs], 1e-3)
    f = torch.relu if act == "relu" else F.silu
    x = torch.randn(members, batch, sizes[0], device=device)
    y = torch.randn(members, batch, obs_dim + 1, device=device)

    def step() -> None:
        h = x
        for i, (w, b) in enumerate(zip(ws, bs, strict=True)):
            h = torch.baddbmm(b, h, w)
            if i < len(ws) - 1:
                h = f(h)
        mean, logvar = h.chunk(2, -1)
        logvar = logvar.clamp(-10, 0.5)
        loss = (((mean - y) ** 2) * torch.exp(-logvar) + logvar).mean()
        loss = loss + sum(5e-5 * 0.5 * (w**2).sum() for w in ws)
        opt.zero_grad()
        loss.backward()
        opt.step()

    return step


def _plain(step: Callable[[], None]) -> Callable[[], int]:
    """``step`` ten times per call, returning 10, as plain PyTorch runs it: without the flush of
    denormals the tuned code sets."""

    def ten() -> int:
        torch.set_flush_denormal(False)
        try:
            for _ in range(10):
                step()
            return 10
        finally:
            torch.set_flush_denormal(True)

    return ten


def print_eager(dev: torch.device, seconds: float) -> None:
    """Plain-PyTorch SAC and ensemble steps against the tuned fp32 code, measured alternately."""
    r = rates({"eager": _plain(eager_sac_update(OBS, ACT, BATCH, dev)), "tuned": sac_step(dev, "fp32")}, seconds, dev)
    print(f"sac     [eager] {r['eager']:9.1f} updates/s   (plain PyTorch; tuned fp32 alongside: {r['tuned']:.1f}, "
          f"x{r['tuned'] / r['eager']:.2f})")
    small = {"eager": _plain(eager_sac_update(*SMALL_DIMS, BATCH, dev, hidden=64, layers=2)),
             "tuned": sac_step(dev, "fp32", hidden=(64, 64), dims=SMALL_DIMS)}
    r = rates(small, seconds, dev)
    print(f"sac     [eager] {r['eager']:9.1f} updates/s   (plain PyTorch, 2x64 on InvertedPendulum's 4-D obs, 1-D act: "
          f"the CI overlay and make demo; tuned fp32 alongside: {r['tuned']:.1f}, x{r['tuned'] / r['eager']:.2f})")
    for width, act in ((400, "relu"), (200, "swish")):
        r = rates({"eager": _plain(eager_model_step(OBS, ACT, width, act, 7, BATCH, dev)),
                   "tuned": model_step(dev, width, act, "fp32")}, seconds, dev)
        print(f"model   [eager] {r['eager']:9.1f} steps/s     (plain bmm ensemble 7 x 4x{width} {act}; tuned fp32 "
              f"alongside: {r['tuned']:.1f}, x{r['tuned'] / r['eager']:.2f})")
