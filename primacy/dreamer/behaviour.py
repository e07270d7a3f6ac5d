"""DreamerV2's behaviour learning: actor and critic trained on imagined trajectories.

From every posterior state of the training batch (gradients stopped), the world model
imagines ``H`` steps with the actor's actions through the transition predictor. The
critic regresses λ-returns computed with a slow target critic; the actor maximises them
by REINFORCE (discrete actions) or by backpropagating through the imagined dynamics
(continuous ones), plus an entropy bonus (DreamerV2 Sec. 2, Eqs. 4-6). The world
model's parameters are frozen during imagination: no actor or critic gradient reaches them.

Indexing follows DreamerV2's code: step ``t`` of an imagined sequence holds the state,
the action that led to it, its predicted reward and discount; the action taken in state
``t`` is the one stored at ``t + 1`` and is scored with the return from ``t + 1``.
"""

from __future__ import annotations

import contextlib
import copy

import torch
from torch import nn

from primacy.dreamer.config import ActorGrad, BehaviourConfig
from primacy.dreamer.networks import MLP, OneHotDist, TruncatedNormal, glorot
from primacy.dreamer.rssm import State
from primacy.dreamer.world_model import WorldModel, autocast, clip_decay_step, make_adam

__all__ = ["ActorCritic", "lambda_return"]


def lambda_return(reward: torch.Tensor, value: torch.Tensor, discount: torch.Tensor, bootstrap: torch.Tensor,
                  lam: float) -> torch.Tensor:
    """``R_t = r_t + d_t·((1 − λ)·v_{t+1} + λ·R_{t+1})`` backwards from ``R_T = bootstrap`` (time first).

    ``reward``, ``value``, ``discount`` are ``[T, ...]``; ``value[t]`` is v(s_t) and the value after the
    last step is ``bootstrap``. Returns ``[T, ...]``.
    """
    next_values = torch.cat([value[1:], bootstrap[None]], 0)
    inputs = reward + discount * next_values * (1 - lam)
    out, last = [], bootstrap
    for t in reversed(range(reward.shape[0])):
        last = inputs[t] + discount[t] * lam * last
        out.append(last)
    return torch.stack(out[::-1], 0)


@contextlib.contextmanager
def frozen(module: nn.Module):
    """Parameters of ``module`` do not require gradients inside the block."""
    flags = [p.requires_grad for p in module.parameters()]
    for p in module.parameters():
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p, f in zip(module.parameters(), flags, strict=True):
            p.requires_grad_(f)


class ActorCritic(nn.Module):
    """Actor, critic and slow target critic with their optimisers.

    Args:
        feat_dim: width of the RSSM features.
        act_dim: action width; for discrete actions the number of actions.
        discrete: one-hot categorical actor (Atari) instead of a truncated normal (DMC).
        cfg: the ``behaviour.*`` settings.
    """

    def __init__(self, feat_dim: int, act_dim: int, discrete: bool, cfg: BehaviourConfig):
        super().__init__()
        self.cfg, self.discrete, self.act_dim = cfg, discrete, act_dim
        self.actor = glorot(MLP(feat_dim, act_dim if discrete else 2 * act_dim, cfg.layers, cfg.units))
        self.critic = glorot(MLP(feat_dim, 1, cfg.layers, cfg.units))
        self.slow_critic = copy.deepcopy(self.critic).requires_grad_(False)
        self.actor_optim = make_adam(self.actor.parameters(), cfg.actor_lr, cfg.eps)
        self.critic_optim = make_adam(self.critic.parameters(), cfg.critic_lr, cfg.eps)
        self.updates = 0
        grad = cfg.actor_grad
        self.grad = (ActorGrad.reinforce if discrete else ActorGrad.dynamics) if grad is ActorGrad.auto else grad

    def policy(self, feat: torch.Tensor) -> OneHotDist | TruncatedNormal:
        out = self.actor(feat).float()
        if self.discrete:
            return OneHotDist(out)
        mean, std = out.chunk(2, -1)
        return TruncatedNormal(torch.tanh(mean), 2 * torch.sigmoid(std / 2) + self.cfg.min_std)

    def act(self, feat: torch.Tensor, explore: bool, generator: torch.Generator | None = None) -> torch.Tensor:
        dist = self.policy(feat)
        return (dist.sample(generator) if explore else dist.mode()).detach()

    def imagine(self, wm: WorldModel, start: State, generator: torch.Generator | None = None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """Roll the transition predictor ``H`` steps from ``start`` (``[N, ...]``) with the actor.

        Returns ``feat [H+1, N, F]`` (start first) and ``action [H+1, N, A]`` (zeros at the start; step
        t holds the action that led to it). Gradients flow to the actor's actions through the frozen
        world model (used by the ``dynamics`` actor gradient).
        """
        state = start
        feats, actions = [start.feat], [torch.zeros(start.deter.shape[0], self.act_dim, device=start.deter.device)]
        for _ in range(self.cfg.horizon):
            action = self.policy(state.feat.detach()).sample(generator)
            state = wm.rssm.img_step(state, action, generator)
            feats.append(state.feat)
            actions.append(action)
        return torch.stack(feats), torch.stack(actions)

    def update(self, wm: WorldModel, post: State, is_terminal: torch.Tensor, generator: torch.Generator | None = None
               ) -> dict[str, torch.Tensor]:
        """One actor and one critic step on trajectories imagined from every posterior state of the batch."""
        cfg, dev = self.cfg, post.deter.device
        start = post.detach().map(lambda x: x.reshape(-1, *x.shape[2:]))
        with frozen(wm), autocast(cfg.precision, dev):
            feat, action = self.imagine(wm, start, generator)
            reward = wm.reward(feat).squeeze(-1).float()
            if wm.discount is not None:
                disc = torch.sigmoid(wm.discount(feat).squeeze(-1).float())
                first = cfg.discount * (1.0 - is_terminal.reshape(-1).float())
                disc = torch.cat([first[None], disc[1:]], 0)
            else:
                disc = torch.full_like(reward, cfg.discount)
            value = self.slow_critic(feat).squeeze(-1).float()
            target = lambda_return(reward[:-1], value[:-1], disc[:-1], value[-1], cfg.lam)
            weight = torch.cumprod(torch.cat([torch.ones_like(disc[:1]), disc[:-1]], 0), 0).detach()
            policy = self.policy(feat[:-2].detach())
            if self.grad is ActorGrad.dynamics:
                objective = target[1:]
            else:
                baseline = self.slow_critic(feat[:-2]).squeeze(-1).float()
                objective = policy.log_prob(action[1:-1].detach()) * (target[1:] - baseline).detach()
            entropy = policy.entropy()
            actor_loss = -(weight[:-2] * (objective + cfg.entropy * entropy)).mean()
        self.actor_optim.zero_grad(set_to_none=True)
        actor_loss.backward()
        actor_norm = clip_decay_step(self.actor_optim, cfg.clip, cfg.weight_decay)
        with autocast(cfg.precision, dev):
            critic = self.critic(feat[:-1].detach()).squeeze(-1).float()
            critic_loss = (weight[:-1] * 0.5 * (critic - target.detach()).square()).mean()
        self.critic_optim.zero_grad(set_to_none=True)
        critic_loss.backward()
        critic_norm = clip_decay_step(self.critic_optim, cfg.clip, cfg.weight_decay)
        self.updates += 1
        if self.updates % cfg.slow_every == 0:
            self.slow_critic.load_state_dict(self.critic.state_dict())
        return {"actor_loss": actor_loss.detach(), "critic_loss": critic_loss.detach(),
                "actor_entropy": entropy.mean().detach(), "imagined_reward": reward.mean().detach(),
                "imagined_return": target[0].mean().detach(), "actor_grad_norm": actor_norm.detach(),
                "critic_grad_norm": critic_norm.detach()}

    def optimizers(self) -> dict[str, torch.optim.Optimizer]:
        return {"actor": self.actor_optim, "critic": self.critic_optim}

    def state_dict(self, *args, **kwargs):  # modules, optimisers and the update count together
        return {"modules": super().state_dict(), "actor_optim": self.actor_optim.state_dict(),
                "critic_optim": self.critic_optim.state_dict(), "updates": self.updates}

    def load_state_dict(self, state, strict: bool = True):
        super().load_state_dict(state["modules"], strict=strict)
        self.actor_optim.load_state_dict(state["actor_optim"])
        self.critic_optim.load_state_dict(state["critic_optim"])
        self.updates = int(state["updates"])
