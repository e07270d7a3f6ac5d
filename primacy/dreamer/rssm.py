"""DreamerV2's recurrent state-space model with discrete latents (Hafner et al. 2021, Sec. 2).

The paper (Sec. 4.1; Appendix B) splits the RSSM into a *recurrent model*
``h_t = f(h_{t-1}, z_{t-1}, a_{t-1})``, a *representation model* (posterior)
``q(z_t | h_t, x_t)`` and a *transition predictor* (prior) ``p(ẑ_t | h_t)``, and resets
only the transition predictor's hidden layer, because behaviour learning imagines with it.
The module names here are those: ``recurrent`` (input layer + GRU cell),
``representation`` and ``transition_predictor`` (``hidden`` layers, then ``logits``).

The transition predictor has ``predictor_layers`` hidden layers: 1 by default, as the
paper's text says and official DreamerV2 has; the paper's cited PyTorch code
(vincent-thevenin/DreamerV2-Pytorch) has 2 (``model.predictor_layers=2``). With one, the
layer the paper resets is ``transition_predictor.hidden.0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from primacy.dreamer.config import WorldModelConfig
from primacy.dreamer.networks import LayerNormGRUCell, OneHotDist

__all__ = ["RSSM", "State", "kl_balanced"]


@dataclass
class State:
    """An RSSM state: ``deter [..., deter]`` and ``stoch [..., stoch, classes]`` (one-hot samples)
    with the ``logits`` they were drawn from."""

    deter: torch.Tensor
    stoch: torch.Tensor
    logits: torch.Tensor

    @property
    def feat(self) -> torch.Tensor:
        """``[z (flattened), h]``: what heads, actor and critic read."""
        return torch.cat([self.stoch.flatten(-2), self.deter], -1)

    def detach(self) -> State:
        return State(self.deter.detach(), self.stoch.detach(), self.logits.detach())

    def map(self, fn) -> State:
        return State(fn(self.deter), fn(self.stoch), fn(self.logits))


class Predictor(nn.Module):
    """``layers`` × (Linear, ELU) then the logits of ``stoch × classes``."""

    def __init__(self, inp: int, hidden: int, layers: int, stoch: int, classes: int):
        super().__init__()
        dims = [inp] + [hidden] * layers
        pairs = zip(dims, dims[1:], strict=False)
        self.hidden = nn.Sequential(*[m for a, b in pairs for m in (nn.Linear(a, b), nn.ELU())])
        self.logits = nn.Linear(hidden, stoch * classes)
        self.shape = (stoch, classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.logits(self.hidden(x)).unflatten(-1, self.shape)


class Recurrent(nn.Module):
    """``h_t = GRU([ELU(W·[z_{t-1}, a_{t-1}])], h_{t-1})``."""

    def __init__(self, stoch_dim: int, act_dim: int, hidden: int, deter: int):
        super().__init__()
        self.inp = nn.Sequential(nn.Linear(stoch_dim + act_dim, hidden), nn.ELU())
        self.cell = LayerNormGRUCell(hidden, deter)

    def forward(self, deter: torch.Tensor, stoch: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.cell(self.inp(torch.cat([stoch.flatten(-2), action], -1)), deter)


class RSSM(nn.Module):
    """Recurrent model, representation model (posterior) and transition predictor (prior)."""

    def __init__(self, embed_dim: int, act_dim: int, cfg: WorldModelConfig):
        super().__init__()
        self.cfg = cfg
        stoch_dim = cfg.stoch * cfg.classes
        self.recurrent = Recurrent(stoch_dim, act_dim, cfg.hidden, cfg.deter)
        self.representation = Predictor(cfg.deter + embed_dim, cfg.hidden, 1, cfg.stoch, cfg.classes)
        self.transition_predictor = Predictor(cfg.deter, cfg.hidden, cfg.predictor_layers, cfg.stoch, cfg.classes)

    def initial(self, batch: int, device: torch.device) -> State:
        """The zero state a sequence starts from (and restarts from at ``is_first``)."""
        c = self.cfg
        return State(torch.zeros(batch, c.deter, device=device), torch.zeros(batch, c.stoch, c.classes, device=device),
                     torch.zeros(batch, c.stoch, c.classes, device=device))

    def img_step(self, prev: State, action: torch.Tensor, generator: torch.Generator | None = None,
                 sample: bool = True) -> State:
        """One step of imagination: recurrent model, then a latent from the transition predictor."""
        deter = self.recurrent(prev.deter, prev.stoch, action)
        logits = self.transition_predictor(deter)
        dist = OneHotDist(logits)
        return State(deter, dist.sample(generator) if sample else dist.mode(), logits)

    def obs_step(self, prev: State, action: torch.Tensor, embed: torch.Tensor, is_first: torch.Tensor,
                 generator: torch.Generator | None = None, sample: bool = True) -> tuple[State, State]:
        """One filtering step: ``(posterior, prior)``. Where ``is_first`` is 1 the previous state
        and action are zeroed first (a new episode starts from the initial state)."""
        keep = (1.0 - is_first.float()).unsqueeze(-1)
        prev = State(prev.deter * keep, prev.stoch * keep.unsqueeze(-1), prev.logits)
        action = action * keep
        deter = self.recurrent(prev.deter, prev.stoch, action)
        prior_logits = self.transition_predictor(deter)
        post_logits = self.representation(torch.cat([deter, embed], -1))
        post = OneHotDist(post_logits)
        stoch = post.sample(generator) if sample else post.mode()
        return State(deter, stoch, post_logits), State(deter, stoch, prior_logits)

    def observe(self, embed: torch.Tensor, action: torch.Tensor, is_first: torch.Tensor, start: State | None = None,
                generator: torch.Generator | None = None) -> tuple[State, torch.Tensor]:
        """Filter a batch of sequences: ``embed [B, T, E]``, ``action [B, T, A]`` (the action that led to
        each step), ``is_first [B, T]``. Returns the posteriors ``[B, T, ...]`` and the prior logits."""
        b, t = embed.shape[:2]
        state = start if start is not None else self.initial(b, embed.device)
        posts, priors = [], []
        for i in range(t):
            state, prior = self.obs_step(state, action[:, i], embed[:, i], is_first[:, i], generator)
            posts.append(state)
            priors.append(prior.logits)
        post = State(torch.stack([p.deter for p in posts], 1), torch.stack([p.stoch for p in posts], 1),
                     torch.stack([p.logits for p in posts], 1))
        return post, torch.stack(priors, 1)


def _kl(lhs_logits: torch.Tensor, rhs_logits: torch.Tensor) -> torch.Tensor:
    """KL(lhs ‖ rhs) of independent categoricals ``[..., stoch, classes]``, summed over latents."""
    lp, rp = torch.log_softmax(lhs_logits.float(), -1), torch.log_softmax(rhs_logits.float(), -1)
    return (lp.exp() * (lp - rp)).sum((-2, -1))


def kl_balanced(post_logits: torch.Tensor, prior_logits: torch.Tensor, balance: float, free: float
                ) -> tuple[torch.Tensor, torch.Tensor]:
    """KL balancing (DreamerV2 Sec. 2, Alg. 2): ``balance · max(mean KL(sg(post) ‖ prior), free)
    + (1 − balance) · max(mean KL(post ‖ sg(prior)), free)``; the first term trains the prior
    (transition predictor), the second the posterior. Returns ``(loss, mean KL)``."""
    to_prior = _kl(post_logits.detach(), prior_logits).mean()
    to_post = _kl(post_logits, prior_logits.detach()).mean()
    loss = balance * to_prior.clamp_min(free) + (1 - balance) * to_post.clamp_min(free)
    return loss, to_prior.detach()
