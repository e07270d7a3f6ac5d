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
from dataclasses import dataclass
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor

from primacy.fields import at_least, in_range, positive, setting, widths
from primacy.nn import backprop
from primacy.nn.adam_step import adam_step
from primacy.nn.ensemble import AUTO_DEFAULT, PRECISION_HELP, Activation, EnsembleMLP, Precision, init_block_
from primacy.nn.reset import ResetSpec, reset_
from primacy.nn.seed_slices import cut_module, cut_optimizer, join_modules, join_optimizers
from primacy.nn.step_graph import StepGraph

__all__ = ["SAC", "SACConfig", "squashed_gaussian", "tanh_gaussian_log_prob"]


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

    Uses ``log(1 - tanh(u)^2) = 2 * (log 2 - u - softplus(-2u))``, which stays finite where
    ``tanh(u)`` rounds to ±1.

    Args:
        eps: standard-normal noise ``[..., a]``.
        log_std: log standard deviation ``[..., a]``.
        pre_tanh: the Gaussian sample ``u`` ``[..., a]``.

    Returns:
        ``[...]``: log-density of the squashed action.
    """
    gauss = -0.5 * eps.square() - log_std - _HALF_LOG_2PI
    log_det = 2.0 * (_LOG_2 - pre_tanh - F.softplus(-2.0 * pre_tanh))
    return (gauss - log_det).sum(-1)


def _adam(params: list[Tensor], lr: float) -> torch.optim.Adam:
    """Adam, fused when the parameters' device supports it."""
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except RuntimeError:
        return torch.optim.Adam(params, lr=lr)


def squashed_gaussian(
    actor: EnsembleMLP, obs: Tensor, deterministic: bool = False, precision: str = "fp32",
    members: Tensor | None = None, generator: torch.Generator | None = None,
) -> tuple[Tensor, Tensor | None]:
    """The tanh-Gaussian policy of ``actor`` (an MLP that outputs mean and log-std), per member.

    ``obs`` is ``[M, B, o]`` (one batch per member; with ``members``, one per chosen member) or
    ``[B, o]`` (the same batch for every member). Returns an action ``[M, B, a]`` in ``[-1, 1]``
    and its log-prob ``[M, B]`` (``None`` when ``deterministic``: then the action is ``tanh(mean)``).
    The noise comes from ``generator`` when one is given, else from the global RNG.
    """
    out = actor.mixed(obs, precision, members)  # the output layer in fp32 (EnsembleMLP.mixed)
    mean, log_std = out.chunk(2, dim=-1)
    if deterministic:
        return torch.tanh(mean), None
    log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
    eps = torch.randn_like(mean) if generator is None else torch.randn(
        mean.shape, generator=generator, device=mean.device, dtype=mean.dtype)
    pre_tanh = mean + log_std.exp() * eps
    return torch.tanh(pre_tanh), tanh_gaussian_log_prob(eps, log_std, pre_tanh)


def _flat(grads: list[tuple[Tensor, Tensor]]) -> list[Tensor]:
    """Layer gradients ``[(d weight, d bias), ...]`` in the network's parameter order."""
    return [g for pair in grads for g in pair]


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
        self._critic_params = list(self.critic.parameters())
        self._target_params = list(self.critic_target.parameters())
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
        return action, logp

    def _act(self, obs: Tensor, deterministic: bool, seed: int | None) -> tuple[Tensor, Tensor | None]:
        obs = obs.to(device=self.device, dtype=self.actor.head.weight.dtype)
        single = obs.dim() == (1 if seed is not None else 2)
        x = obs.unsqueeze(-2) if single else obs
        members = None if seed is None else self._members(seed, 1)
        action, logp = squashed_gaussian(self.actor, x, deterministic, self.cfg.precision, members)
        if seed is not None:
            action = action.squeeze(0)
            logp = None if logp is None else logp.squeeze(0)
        if single:
            return action.squeeze(-2), None if logp is None else logp.squeeze(-1)
        return action, logp

    def _policy(self, obs: Tensor, generator: torch.Generator | None = None) -> tuple[Tensor, Tensor]:
        """A sampled action ``[S, B, a]`` and its log-prob ``[S, B]`` for ``obs [S, B, o]`` (noise from
        ``generator``, else the global RNG)."""
        return squashed_gaussian(self.actor, obs, False, self.cfg.precision, generator=generator)

    @staticmethod
    def _twin_input(obs: Tensor, act: Tensor) -> Tensor:
        """``obs ‖ act`` of ``[S, B, ...]`` as the critics' ``[2S, B, o + a]`` input: seed s's batch to its twins."""
        x = torch.cat([obs, act], -1)
        s, b, d = x.shape
        return x.unsqueeze(1).expand(s, 2, b, d).reshape(2 * s, b, d)

    def _q(self, net: EnsembleMLP, obs: Tensor, act: Tensor) -> Tensor:
        """``[S, 2, B]`` values of ``net`` (critic or target) for ``[S, B, ...]``, matmuls in ``cfg.precision``."""
        s, b = obs.shape[:2]
        return net.mixed(self._twin_input(obs, act), self.cfg.precision).view(s, 2, b)  # fp32 output layer

    @torch.no_grad()
    def q_value(self, obs: Tensor, act: Tensor, seed: int | None = None) -> Tensor:
        """Both online critics' values (no grad): ``[S, 2, B]`` for ``[S, B, ...]``; with ``seed``, that
        seed's ``[2, B]`` for ``obs [B, o]`` and ``act [B, a]``."""
        if seed is None:
            return self._q(self.critic, obs, act)
        x = torch.cat([obs, act], -1)
        return self.critic.mixed(x, self.cfg.precision, self._members(seed, 2)).squeeze(-1)

    @torch.no_grad()
    def min_q(self, obs: Tensor, act: Tensor, seed: int | None = None) -> Tensor:
        """The clipped double-Q value ``min(Q1, Q2)``: ``[S, B]``, or ``[B]`` with ``seed`` (no grad)."""
        return self.q_value(obs, act, seed).amin(-2)

    @torch.no_grad()
    def update(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """One gradient step of every seed: critics, then actor and temperature, then Polyak targets.

        The gradients are written out (``nn/backprop.py``) rather than recorded by autograd, and each
        of the two steps is one fused Adam call (``nn/adam_step.py``): at small sizes on a CPU that
        framework work, not arithmetic, is what an update costs (issue 23). One actor pass serves both
        the target's next actions and the actor loss (the actor does not change between them), with
        one noise draw, next-state rows first.

        Args:
            batch: ``obs [S, B, o]``, ``act [S, B, a]``, ``rew [S, B]``, ``next_obs [S, B, o]``,
                ``done [S, B]`` (float or bool; 1 stops the bootstrap).

        Returns:
            Detached ``[S]`` tensors, one value per seed: ``critic_loss``, ``actor_loss``, ``alpha``
            (used in this step), ``entropy`` (``-mean log_pi`` of the actor's sample) and ``q_mean``.
        """
        obs, rew, done, next_obs = batch["obs"], batch["rew"], batch["done"], batch["next_obs"]
        s, b, o = obs.shape
        precision = self.cfg.precision
        alpha = self.alpha
        a = alpha.unsqueeze(-1)  # [S, 1] against [S, B]
        out, actor_tape = backprop.forward(self.actor, torch.cat([next_obs, obs], 1), precision)
        mean, raw_log_std = out.chunk(2, dim=-1)
        log_std = raw_log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
        std = log_std.exp()
        eps = torch.randn_like(mean)
        pre_tanh = mean + std * eps
        action = torch.tanh(pre_tanh)
        all_logp = tanh_gaussian_log_prob(eps, log_std, pre_tanh)  # [S, 2B]: next-state rows, then obs rows
        next_logp, logp, act_pi = all_logp[:, :b], all_logp[:, b:], action[:, b:]

        q_next = backprop.forward(self.critic_target, self._twin_input(next_obs, action[:, :b]), precision)[0]
        q_next = q_next.view(s, 2, b).amin(-2)
        target = rew + self.cfg.gamma * (1.0 - done.to(rew.dtype)) * (q_next - a * next_logp)
        q, tape = backprop.forward(self.critic, self._twin_input(obs, batch["act"]), precision)
        diff = q.view(s, 2, b) - target.unsqueeze(-2)
        critic_losses = 0.5 * diff.square().mean(-1).sum(-1)  # [S]
        grads, _ = backprop.backward(self.critic, tape, (diff / b).view(2 * s, b, 1))
        adam_step([self.critic_optim], [_flat(grads)])

        # The actor loss mean_B(alpha * log_pi - min Q) through the freshly stepped critics: only the action
        # gradient passes through them. min splits its gradient evenly between ties, as autograd's amin does.
        q_pi_twins, critic_tape = backprop.forward(self.critic, self._twin_input(obs, act_pi), precision)
        q_pi_twins = q_pi_twins.view(s, 2, b)
        q_pi = q_pi_twins.amin(-2)
        ties = (q_pi_twins == q_pi.unsqueeze(-2)).to(q_pi.dtype)
        grad_q = (ties / (-b * ties.sum(-2, keepdim=True))).view(2 * s, b, 1)
        _, grad_x = backprop.backward(self.critic, critic_tape, grad_q, weights=False, input_cols=slice(o, None))
        grad_act = grad_x.view(s, 2, b, -1).sum(1)
        a3 = a.unsqueeze(-1)  # [S, 1, 1] against [S, B, a]
        # d log_pi / d u = 2 tanh(u) (the log-det term), and log_std enters log_pi once more on its own (-1);
        # clamp passes the gradient inside its bounds only.
        grad_pre = a3 * (2.0 / b) * act_pi + grad_act * (1.0 - act_pi.square())
        inside = (raw_log_std[:, b:] >= LOG_STD_MIN) & (raw_log_std[:, b:] <= LOG_STD_MAX)
        grad_log_std = (grad_pre * std[:, b:] * eps[:, b:] - a3 / b) * inside
        actor_grads, _ = backprop.backward(self.actor, actor_tape.rows(slice(b, None)),
                                           torch.cat([grad_pre, grad_log_std], -1))
        alpha_grad = -(logp + self.target_entropy).mean(-1)  # of -mean_B(log_alpha * (log_pi + target entropy))
        adam_step([self.actor_optim, self.alpha_optim], [_flat(actor_grads), [alpha_grad]])

        self.update_target()
        return {"critic_loss": critic_losses, "actor_loss": (a * logp - q_pi).mean(-1), "alpha": alpha,
                "entropy": -logp.mean(-1), "q_mean": q.view(s, 2, b).mean((-2, -1))}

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
    def reset_agent(self, generators: list[torch.Generator | None] | None = None) -> None:
        """Full agent reset of every seed (Nikishin et al. 2022): fresh actor, critics, targets,
        temperature, optimizers.

        Seed ``s``'s layers are re-drawn from their initialiser with ``generators[s]`` (``None``: the
        global RNG), in a one-seed agent's order (actor, then critics), by the reset operator; targets
        are copied from the fresh critics, ``log_alpha`` returns to ``log(cfg.init_alpha)`` and every
        optimizer state is dropped, so no Adam moment or step count survives (as if the optimizers
        were rebuilt). The config and target entropy are kept.
        """
        spec = ResetSpec("all", optimizer="keep")
        for s, g in enumerate(generators or [None] * self.seeds):
            reset_(self.actor, spec, g, block=(s, 1))
            reset_(self.critic, spec, g, block=(2 * s, 2))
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
