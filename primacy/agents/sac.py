"""Soft actor-critic with fused twin critics and an agent reset.

SAC as in Haarnoja et al. 2018 ("Soft Actor-Critic Algorithms and Applications"): a
tanh-squashed Gaussian actor, clipped double-Q targets with the entropy term, and automatic
entropy tuning of a learned temperature. The two critics are one :class:`EnsembleMLP` with
``members=2`` and their targets a second one, so each critic pass is one batched matmul
per layer (DESIGN.md, "Vectorised by construction").

Choices and deviations:
    * log-std is clamped to ``[-20, 2]`` (as in softlearning, official MBPO's SAC).
    * Layers use PyTorch's default ``nn.Linear`` init (``init="uniform"``), not the Keras
      Glorot-uniform default of the TF code.
    * Critic loss is ``0.5 * sum over critics of MSE``; the temperature loss is written in
      ``log_alpha`` (``-log_alpha * (log_pi + target_entropy)``), as in softlearning.
    * One :meth:`SAC.update` steps the critics first, then the actor and temperature
      (against the freshly updated critics and the pre-update temperature), then the
      targets (the order of SpinUp/SB3; softlearning steps all from one graph).
    * :meth:`SAC.reset_agent` (Nikishin et al. 2022) goes through the reset operator
      (``ResetSpec("all")`` on each seed's actor and critics) and drops every optimizer
      state; ``log_alpha`` goes back to ``log(init_alpha)``.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, Literal, overload

import torch
import torch.nn.functional as F
from torch import Tensor

from primacy.fields import at_least, in_range, positive, setting, widths
from primacy.nn.adam_step import adam_step
from primacy.nn.backprop import FusedMLP, joined_input
from primacy.nn.ensemble import AUTO_DEFAULT, PRECISION_HELP, Activation, EnsembleMLP, Precision, init_block_
from primacy.nn.reset import OptimizerReset, ResetSpec, reset_
from primacy.nn.seed_slices import cut_module, cut_optimizer, join_modules, join_optimizers
from primacy.nn.step_graph import StepGraph

__all__ = ["SAC", "AgentReset", "Backprop", "SACConfig", "squashed_gaussian", "squashed_log_prob",
           "tanh_gaussian_log_prob"]


class AgentReset(str, Enum):
    """What the agent reset re-draws."""

    all = "all"  # actor, critics, targets (the fresh critics' copies), temperature, optimizers: Nikishin et al. 2022
    networks = "networks"  # actor, critics and targets (each drawn anew); temperature and optimizers kept: paper's code

    def describe(self) -> str:
        """What a reset event's line says was reset."""
        return ("reset actor, critics, targets, temperature and their optimizers" if self is AgentReset.all
                else "re-drew actor, critics and targets (temperature and optimizers kept)")


class Backprop(str, Enum):
    fused = "fused"  # nn/backprop.py: each EnsembleMLP one autograd node, its backward written once by hand
    autograd = "autograd"  # the module's own forward, recorded op by op


@dataclass(frozen=True)
class SACConfig:
    """Soft actor-critic (``agent.*``)."""

    hidden: list[int] = setting([256, 256, 256], "actor and critic hidden widths (paper Table 7: 3x256)")
    act: Activation = setting(Activation.relu, "activation of actor and critics: relu | swish | silu | tanh | elu")
    lr: float = setting(3e-4, "Adam learning rate of actor, critics and temperature")
    gamma: float = setting(0.99, "discount")
    tau: float = setting(5e-3, "Polyak rate of the target critics")
    batch_size: int = setting(256, "minibatch size")
    utd: int = setting(20, "agent updates per env step (paper Table 6: HalfCheetah 40, others 20)")
    target_entropy: float | None = setting(
        None, "entropy target; null = the algorithm's rule (MBPO: official per-env values, REFERENCE §2; SAC: -|A|)")
    init_alpha: float = setting(1.0, "initial temperature")
    precision: Precision = setting(Precision.auto, PRECISION_HELP + AUTO_DEFAULT)
    backprop: Backprop = setting(
        Backprop.fused, "how the networks are differentiated: fused (each MLP one autograd node with a hand-written "
        "backward; fast at small sizes) | autograd (the networks' own forward under autograd: any layer)")

    def __post_init__(self) -> None:
        widths("agent.hidden", self.hidden)
        positive("agent.lr", self.lr)
        in_range("agent.gamma", self.gamma, 0.0, 1.0, open_low=True)
        in_range("agent.tau", self.tau, 0.0, 1.0, open_low=True)
        positive("agent.batch_size", self.batch_size)
        at_least("agent.utd", self.utd, 0)
        positive("agent.init_alpha", self.init_alpha)
        if self.target_entropy is not None:
            in_range("agent.target_entropy", self.target_entropy, -1e6, 1e6)


LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0
_HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)
_LOG_2 = math.log(2.0)


def tanh_gaussian_log_prob(eps: Tensor, log_std: Tensor, pre_tanh: Tensor) -> Tensor:
    """Log-density of ``tanh(u)`` for ``u = mean + exp(log_std) * eps``, summed over the last axis.

    ``log N(u) − log(1 − tanh(u)²)`` with ``log(1 − tanh(u)²) = 2 (log 2 − u − softplus(−2u))``, which stays
    finite where ``tanh(u)`` rounds to ±1; the terms of ``eps`` alone are gathered apart (as few autograd
    nodes as the formula allows: each costs about 10 µs on a CPU).

    Args:
        eps: standard-normal noise ``[..., a]``.
        log_std: log standard deviation ``[..., a]``.
        pre_tanh: the Gaussian sample ``u`` ``[..., a]``.

    Returns:
        ``[...]``: log-density of the squashed action.
    """
    minus_2u = -2.0 * pre_tanh
    rest = torch.sub(log_std + minus_2u, F.softplus(minus_2u), alpha=2.0)  # log_std − 2u − 2 softplus(−2u)
    return (-0.5 * eps.square() - (_HALF_LOG_2PI + 2.0 * _LOG_2)).sum(-1) - rest.sum(-1)


def _adam(params: Sequence[Tensor], lr: float) -> torch.optim.Adam:
    """Adam, fused when the parameters' device supports it."""
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except RuntimeError:
        return torch.optim.Adam(params, lr=lr)


@overload
def squashed_gaussian(out: Tensor, deterministic: Literal[False] = False, noise: Tensor | None = None,
                      generator: torch.Generator | None = None) -> tuple[Tensor, Tensor]: ...
@overload
def squashed_gaussian(out: Tensor, deterministic: bool, noise: Tensor | None = None,
                      generator: torch.Generator | None = None) -> tuple[Tensor, Tensor | None]: ...
def squashed_gaussian(
    out: Tensor, deterministic: bool = False, noise: Tensor | None = None, generator: torch.Generator | None = None,
) -> tuple[Tensor, Tensor | None]:
    """The tanh-Gaussian policy on an actor's output ``out [..., 2a]`` (mean ‖ log-std): acting, training and
    AutoMBPO's measures all sample here.

    Returns an action ``[..., a]`` in ``[-1, 1]`` and its log-prob ``[...]`` (``None`` when
    ``deterministic``: then the action is ``tanh(mean)``). The log-std is clamped to
    ``[LOG_STD_MIN, LOG_STD_MAX]``. The standard-normal noise is ``noise`` when given, else drawn from
    ``generator``, else from the global RNG. Both outputs are differentiable in ``out``
    (reparameterisation).
    """
    mean, log_std = out.chunk(2, dim=-1)
    if deterministic:
        return torch.tanh(mean), None
    log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
    if noise is None:
        noise = torch.randn_like(mean) if generator is None else torch.randn(
            mean.shape, generator=generator, device=mean.device, dtype=mean.dtype)
    pre_tanh = torch.addcmul(mean, log_std.exp(), noise)  # mean + std * noise
    return torch.tanh(pre_tanh), tanh_gaussian_log_prob(noise, log_std, pre_tanh)


def squashed_log_prob(out: Tensor, action: Tensor, edge: float = 1.0 - 1e-6) -> Tensor:
    """Log-density ``[...]`` of given actions ``[..., a]`` in ``(-1, 1)`` under the policy of ``out [..., 2a]``
    (:func:`squashed_gaussian`'s density); actions are first clipped to ``±edge`` so ``atanh`` stays finite."""
    mean, log_std = out.chunk(2, dim=-1)
    log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
    pre_tanh = torch.atanh(action.clamp(-edge, edge))
    return tanh_gaussian_log_prob((pre_tanh - mean) / log_std.exp(), log_std, pre_tanh)


class SAC:
    """Soft actor-critic on flat observations with actions in ``[-1, 1]``, for ``S`` seeds at once.

    Every run has a leading seed axis (``seeds=1`` for a single run): ``S`` independent agents of
    one config, an actor of ``S`` members, critics of ``2S`` (seed-major: seed ``s``'s twins are
    members ``2s`` and ``2s + 1``), ``log_alpha [S]``, and every loss the sum of the seeds' own.
    Adam is elementwise and nothing is clipped, so each seed learns as an agent of its own would;
    at ``S = 1`` the seed axis is a dimension of size one that every reduction coalesces away.

    Args:
        obs_dim: observation width ``o``.
        act_dim: action width ``a``; the caller rescales actions to the env's bounds.
        cfg: hyper-parameters (hidden widths, activation, lr, gamma, tau, init_alpha).
        target_entropy: entropy the temperature is tuned towards (e.g. ``-act_dim``).
        device: where networks and optimizer states live.
        seeds: ``S``, the number of seeds (batches are ``[S, B, ...]``).
        graphs: on CUDA, :meth:`updates` replays its ``n`` updates from one CUDA graph
            (:class:`~primacy.nn.step_graph.StepGraph`); elsewhere it is ignored.

    A seed's state in the checkpoint is a one-seed SAC's (:meth:`seed_state`, :meth:`load_seed_states`).

    Example:
        >>> agent = SAC(11, 3, SACConfig(hidden=[32, 32]), target_entropy=-1.0, seeds=2)
        >>> agent.act(torch.zeros(2, 5, 11)).shape
        torch.Size([2, 5, 3])
    """

    ROWS = {"actor": 1, "critic": 2, "critic_target": 2}
    """Members per seed of each network (the critics and their targets are twins)."""
    OPTIM_ROWS = {"actor_optim": 1, "critic_optim": 2, "alpha_optim": 0}  # 0: log_alpha, one entry per seed

    def __init__(
        self, obs_dim: int, act_dim: int, cfg: SACConfig, target_entropy: float, device: torch.device | str = "cpu",
        seeds: int = 1, graphs: bool = False,
    ):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        self.obs_dim, self.act_dim, self.cfg, self.seeds = obs_dim, act_dim, cfg, seeds
        self.target_entropy = float(target_entropy)
        self.device = torch.device(device)
        with self.device:
            self.actor = EnsembleMLP(seeds, obs_dim, cfg.hidden, 2 * act_dim, cfg.act, init="uniform")
            self.critic = EnsembleMLP(2 * seeds, obs_dim + act_dim, cfg.hidden, 1, cfg.act, init="uniform")
            self.critic_target = EnsembleMLP(2 * seeds, obs_dim + act_dim, cfg.hidden, 1, cfg.act, init="uniform")
            self.log_alpha = torch.full((seeds,), math.log(cfg.init_alpha), requires_grad=True)
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.critic_target.requires_grad_(False)
        # The fused passes (nn/backprop.py), built now so that a network they cannot differentiate is refused
        # here; with backprop=autograd the networks' own forward runs under autograd.
        self._fused = {id(net): FusedMLP(net, f"agent.{name}") for name, net in
                       (("actor", self.actor), ("critic", self.critic), ("critic_target", self.critic_target))
                       } if cfg.backprop == Backprop.fused else None
        self._actor_params: list[Tensor] = list(self.actor.parameters())
        self._critic_params: list[Tensor] = list(self.critic.parameters())
        self._target_params: list[Tensor] = list(self.critic_target.parameters())
        self._make_optimizers()
        self._graph = StepGraph(self._updates, [self.actor, self.critic, self.critic_target],
                                [self.actor_optim, self.critic_optim, self.alpha_optim], [self.log_alpha], graphs)

    def _make_optimizers(self) -> None:
        self.actor_optim = _adam(list(self.actor.parameters()), self.cfg.lr)
        self.critic_optim = _adam(self._critic_params, self.cfg.lr)
        self.alpha_optim = _adam([self.log_alpha], self.cfg.lr)

    @property
    def alpha(self) -> Tensor:
        """The temperatures ``exp(log_alpha)``, detached, ``[S]``."""
        return self.log_alpha.detach().exp()

    def _members(self, seed: int, rows: int) -> Tensor:
        return torch.arange(rows * seed, rows * (seed + 1), device=self.device)

    @torch.no_grad()
    def act(self, obs: Tensor, deterministic: bool = False, seed: int | None = None) -> Tensor:
        """Actions in ``[-1, 1]``: for ``obs [S, B, o]`` (→ ``[S, B, a]``) or one observation per seed
        ``[S, o]`` (→ ``[S, a]``); with ``seed``, seed ``seed``'s for ``[B, o]`` (→ ``[B, a]``) or ``[o]``."""
        return self._act(obs, deterministic, seed)[0]

    @torch.no_grad()
    def act_with_log_prob(self, obs: Tensor) -> tuple[Tensor, Tensor]:
        """Sampled actions ``[S, a]`` for one observation per seed ``[S, o]`` and their log-densities ``[S]``
        under the policy that drew them (the same draws as :meth:`act`)."""
        action, logp = self._act(obs, False, None)
        assert logp is not None  # a sampled action has a density
        return action, logp

    def _act(self, obs: Tensor, deterministic: bool, seed: int | None) -> tuple[Tensor, Tensor | None]:
        obs = obs.to(device=self.device, dtype=self.actor.head.weight.dtype)
        single = obs.dim() == (1 if seed is not None else 2)
        x = obs.unsqueeze(-2) if single else obs
        members = None if seed is None else self._members(seed, 1)
        action, logp = squashed_gaussian(self.actor.mixed(x, self.cfg.precision, members), deterministic)
        if seed is not None:
            action = action.squeeze(0)
            logp = None if logp is None else logp.squeeze(0)
        if single:
            return action.squeeze(-2), None if logp is None else logp.squeeze(-1)
        return action, logp

    def _net(self, net: EnsembleMLP, *xs: Tensor, weights: bool = True, split: tuple[int, ...] | None = None,
             repeat: int = 1) -> Any:
        """``net``'s fp32 output for ``xs`` joined on the last axis (matmuls in ``cfg.precision``), each
        member-row of the input to ``repeat`` members, differentiable as ``cfg.backprop`` says;
        ``weights=False`` passes gradients to the inputs only, ``split`` cuts the batch axis into parts
        (:class:`~primacy.nn.backprop.FusedMLP`)."""
        if self._fused is not None:
            return self._fused[id(net)](*xs, precision=self.cfg.precision, weights=weights, split=split,
                                        repeat=repeat)
        # weights=False holds without a detach: update asks autograd for the other network's gradients only
        out = net.mixed(joined_input(xs, repeat), self.cfg.precision)
        return out if split is None else tuple(out.split(split, dim=1))

    def _policy(self, obs: Tensor, generator: torch.Generator | None = None) -> tuple[Tensor, Tensor]:
        """A sampled action ``[S, B, a]`` and its log-prob ``[S, B]`` for ``obs [S, B, o]`` (noise from
        ``generator``, else the global RNG)."""
        return squashed_gaussian(self._net(self.actor, obs), generator=generator)

    def _q(self, net: EnsembleMLP, obs: Tensor, act: Tensor, weights: bool = True) -> Tensor:
        """``[S, 2, B]`` values of ``net`` (critic or target) for ``[S, B, ...]``: seed s's ``obs ‖ act`` to its
        twins, matmuls in ``cfg.precision``, an fp32 output layer."""
        s, b = obs.shape[:2]
        return self._net(net, obs, act, weights=weights, repeat=2).view(s, 2, b)

    @torch.no_grad()
    def q_value(self, obs: Tensor, act: Tensor, seed: int | None = None) -> Tensor:
        """Both online critics' values (no grad, the module's own forward): ``[S, 2, B]`` for ``[S, B, ...]``;
        with ``seed``, that seed's ``[2, B]`` for ``obs [B, o]`` and ``act [B, a]``."""
        if seed is not None:
            x = torch.cat([obs, act], -1)
            return self.critic.mixed(x, self.cfg.precision, self._members(seed, 2)).squeeze(-1)
        s, b = obs.shape[:2]
        return self.critic.mixed(joined_input((obs, act), 2), self.cfg.precision).view(s, 2, b)

    @torch.no_grad()
    def min_q(self, obs: Tensor, act: Tensor, seed: int | None = None) -> Tensor:
        """The clipped double-Q value ``min(Q1, Q2)``: ``[S, B]``, or ``[B]`` with ``seed`` (no grad)."""
        return self.q_value(obs, act, seed).amin(-2)

    # ------------------------------------------------------------------ losses
    @torch.no_grad()
    def td_target(self, batch: dict[str, Tensor], next_act: Tensor, next_logp: Tensor, alpha: Tensor) -> Tensor:
        """The clipped double-Q soft target ``y = r + γ (1 − done) (min_twins Q_target(s', a') − α log π(a'|s'))``
        ``[S, B]`` (no gradient), for ``a' ~ π(·|s')`` ``[S, B, a]``, ``log π(a'|s')`` ``[S, B]`` and the
        temperatures ``alpha [S]``."""
        rew, done = batch["rew"], batch["done"]
        q_next = self._q(self.critic_target, batch["next_obs"], next_act).amin(-2)
        return rew + self.cfg.gamma * (1.0 - done.to(rew.dtype)) * (q_next - alpha.unsqueeze(-1) * next_logp)

    def critic_loss(self, batch: dict[str, Tensor], next_act: Tensor, next_logp: Tensor, alpha: Tensor
                    ) -> tuple[Tensor, Tensor]:
        """The TD loss ``0.5 · Σ_twins mean_B (Q(s, a) − y)²`` per seed ``[S]`` with ``y`` the :meth:`td_target`,
        and the online values ``Q(s, a) [S, 2, B]``.

        Args:
            batch: ``obs``, ``act``, ``rew``, ``next_obs``, ``done`` as in :meth:`update`.
            next_act, next_logp: ``a' ~ π(·|s')`` ``[S, B, a]`` and ``log π(a'|s')`` ``[S, B]``.
            alpha: the temperatures ``[S]``.
        """
        target = self.td_target(batch, next_act, next_logp, alpha)
        q = self._q(self.critic, batch["obs"], batch["act"])
        return 0.5 * F.mse_loss(q, target.unsqueeze(-2).expand_as(q), reduction="none").mean(-1).sum(-1), q

    def actor_loss(self, obs: Tensor, action: Tensor, logp: Tensor, alpha: Tensor) -> Tensor:
        """``mean_B (α log π(a|s) − min_twins Q(s, a))`` per seed ``[S]`` for ``a ~ π(·|s)`` (``[S, B, a]``,
        ``logp [S, B]``): its gradient reaches the actor through the action and ``logp``, never the critics'
        weights; ``alpha [S]`` is a constant."""
        q = self._q(self.critic, obs, action, weights=False).amin(-2)
        return (alpha.unsqueeze(-1) * logp - q).mean(-1)

    def alpha_loss(self, logp: Tensor) -> Tensor:
        """The temperature loss ``−log α · mean_B (log π + target entropy)`` per seed ``[S]`` (``logp`` a
        constant), written in ``log_alpha`` as in softlearning."""
        return -(logp.detach() + self.target_entropy).mean(-1) * self.log_alpha

    @torch.no_grad()
    def td_loss(self, batch: dict[str, Tensor], generator: torch.Generator | None = None) -> Tensor:
        """:meth:`critic_loss` of a batch ``[S, B, ...]`` without a step, the next actions drawn from the
        current policy (noise from ``generator``, else the global RNG): ``[S]``."""
        next_act, next_logp = self._policy(batch["next_obs"], generator)
        return self.critic_loss(batch, next_act, next_logp, self.alpha)[0]

    def update(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """One gradient step of every seed: critics, then actor and temperature, then Polyak targets.

        Each loss is :meth:`critic_loss`, :meth:`actor_loss` or :meth:`alpha_loss`, summed over the seeds, and
        its gradient comes from autograd; each of the two steps is one fused Adam call
        (``nn/adam_step.py``). One actor pass serves both the target's next actions and the actor loss (the
        actor does not change between them), with one noise draw, next-state rows first.

        Args:
            batch: ``obs [S, B, o]``, ``act [S, B, a]``, ``rew [S, B]``, ``next_obs [S, B, o]``,
                ``done [S, B]`` (float or bool; 1 stops the bootstrap).

        Returns:
            Detached ``[S]`` tensors, one value per seed: ``critic_loss``, ``actor_loss``, ``alpha``
            (used in this step), ``entropy`` (``-mean log_pi`` of the actor's sample) and ``q_mean``.
        """
        with torch.enable_grad():
            obs = batch["obs"]
            b = obs.shape[1]
            alpha = self.alpha
            next_out, out = self._net(self.actor, torch.cat([batch["next_obs"], obs], 1), split=(b, b))
            noise = torch.randn(*out.shape[:1], 2 * b, out.shape[-1] // 2, device=out.device, dtype=out.dtype)
            with torch.no_grad():
                next_act, next_logp = squashed_gaussian(next_out, noise=noise[:, :b])
            action, logp = squashed_gaussian(out, noise=noise[:, b:])

            critic_loss, q = self.critic_loss(batch, next_act, next_logp, alpha)
            adam_step([self.critic_optim], [torch.autograd.grad(critic_loss.sum(), self._critic_params)])

            actor_loss, alpha_loss = self.actor_loss(obs, action, logp, alpha), self.alpha_loss(logp)
            grads = torch.autograd.grad((actor_loss + alpha_loss).sum(), [*self._actor_params, self.log_alpha])
            adam_step([self.actor_optim, self.alpha_optim], [grads[:-1], grads[-1:]])
        self.update_target()
        return {"critic_loss": critic_loss.detach(), "actor_loss": actor_loss.detach(), "alpha": alpha,
                "entropy": -logp.detach().mean(-1), "q_mean": q.detach().mean((-2, -1))}

    def updates(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """``n`` :meth:`update` steps, the ``i``-th on ``batch[k][i]`` (``[n, S, B, ...]``); returns the
        last step's dict. With ``graphs`` on CUDA, one graph replay."""
        return self._graph(**batch)

    def _updates(self, **batch: Tensor) -> dict[str, Tensor]:
        n = next(iter(batch.values())).shape[0]
        for i in range(n):
            out = self.update({k: v[i] for k, v in batch.items()})
        return out

    @torch.no_grad()
    def update_target(self) -> None:
        """Polyak step ``target ← (1 - tau) · target + tau · critic``, one foreach call."""
        torch._foreach_lerp_(self._target_params, self._critic_params, self.cfg.tau)

    @torch.no_grad()
    def reset_agent(self, generators: list[torch.Generator | None] | None = None,
                    parts: AgentReset = AgentReset.all) -> None:
        """Agent reset of every seed.

        Seed ``s``'s layers are re-drawn from their initialiser with ``generators[s]`` (``None``: the
        global RNG), in a one-seed agent's order (actor, then critics), by the reset operator. With
        ``parts=all`` (Nikishin et al. 2022) the targets are copied from the fresh critics, ``log_alpha``
        returns to ``log(cfg.init_alpha)`` and every optimizer state is dropped, so no Adam moment or step
        count survives (as if the optimizers were rebuilt). With ``parts=networks`` (the paper's code,
        which calls each network's own re-initialisation) the targets get fresh draws of their own, after
        the critics', and the temperature and the optimizers' states are kept. The config and target
        entropy are kept.
        """
        spec = ResetSpec("all", optimizer=OptimizerReset.keep)
        for s, g in enumerate(generators or [None] * self.seeds):
            reset_(self.actor, spec, g, block=(s, 1))
            reset_(self.critic, spec, g, block=(2 * s, 2))
            if parts is AgentReset.networks:
                reset_(self.critic_target, spec, g, block=(2 * s, 2))
        if parts is AgentReset.networks:
            return
        for optim in (self.actor_optim, self.critic_optim, self.alpha_optim):
            optim.state.clear()
        torch._foreach_copy_(self._target_params, self._critic_params)
        self.log_alpha.fill_(math.log(self.cfg.init_alpha))

    @torch.no_grad()
    def init_seed(self, s: int, generator: torch.Generator | None = None) -> None:
        """Draw seed ``s``'s initial weights as a one-seed agent built now would draw them (actor, critics,
        their targets; from ``generator`` or the global RNG); the targets then copy the critics."""
        for net, rows in ((self.actor, 1), (self.critic, 2), (self.critic_target, 2)):
            init_block_(net, s, rows, generator)
        for target, online in zip(self._target_params, self._critic_params, strict=True):
            target[2 * s: 2 * s + 2].copy_(online[2 * s: 2 * s + 2])

    def actor_state(self, s: int) -> dict[str, Tensor]:
        """Seed ``s``'s actor as a one-member actor's ``state_dict`` (what ``policy.pt`` holds)."""
        return cut_module(self.actor.state_dict(), 1, s)

    # ------------------------------------------------------------------ state
    def _live_state(self) -> dict[str, Any]:
        """Networks, targets, ``log_alpha`` and the three optimizer states of all seeds, not copied."""
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "log_alpha": self.log_alpha.detach(),
            "actor_optim": self.actor_optim.state_dict(),
            "critic_optim": self.critic_optim.state_dict(),
            "alpha_optim": self.alpha_optim.state_dict(),
        }

    def state_dict(self) -> dict[str, Any]:
        """A snapshot (deep copy) of networks, targets, ``log_alpha`` and the three optimizer states, all seeds."""
        return copy.deepcopy(self._live_state())

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned; the next update continues bit-identically."""
        missing = {"actor", "critic", "critic_target", "log_alpha", "actor_optim", "critic_optim", "alpha_optim"}
        missing -= state.keys()
        if missing:
            raise KeyError(f"SAC state is missing {sorted(missing)}")
        state = copy.deepcopy(state)  # optimizers would otherwise share tensors with `state`
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        self.actor_optim.load_state_dict(state["actor_optim"])
        self.critic_optim.load_state_dict(state["critic_optim"])
        self.alpha_optim.load_state_dict(state["alpha_optim"])

    def seed_state(self, s: int, state: dict[str, Any] | None = None) -> dict[str, Any]:
        """Seed ``s``'s part of :meth:`state_dict` (or of ``state``), shaped as a one-seed SAC's: what a
        single run's checkpoint holds (actor member ``s``, critic members ``2s``, ``2s + 1``, ``log_alpha[s]``
        and the same rows of every Adam moment)."""
        state = self._live_state() if state is None else state  # every entry below is cut out as a copy
        out: dict[str, Any] = {net: cut_module(state[net], rows, s) for net, rows in self.ROWS.items()}
        out["log_alpha"] = state["log_alpha"][s].clone()
        for name, rows in self.OPTIM_ROWS.items():
            out[name] = cut_optimizer(state[name], rows, s)
        return out

    def load_seed_states(self, states: list[dict[str, Any]]) -> None:
        """Load one one-seed state per seed (:meth:`seed_state`'s inverse); Adam's step counts must agree."""
        if len(states) != self.seeds:
            raise ValueError(f"{len(states)} seed states for an agent of {self.seeds} seeds")
        out: dict[str, Any] = {net: join_modules([st[net] for st in states], rows) for net, rows in self.ROWS.items()}
        out["log_alpha"] = torch.stack([torch.as_tensor(st["log_alpha"]).reshape(()) for st in states])
        for name, rows in self.OPTIM_ROWS.items():
            out[name] = join_optimizers([st[name] for st in states], rows)
        self.load_state_dict(out)
