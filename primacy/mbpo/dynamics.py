"""The probabilistic dynamics ensemble of MBPO (its trainer: ``mbpo/trainer.py``).

Follows the official MBPO (jannerm/mbpo, REFERENCE.md §2): ``M`` Gaussian members predict
the mean and log-variance of ``[reward, Δobs]`` from standardised ``obs‖act``; the
log-variance is soft-clamped between learned bounds. Everything runs with the member axis of
:class:`~primacy.nn.ensemble.EnsembleMLP`, whose members are every seed's (DESIGN.md,
"Vectorised by construction"): no Python loop over members anywhere.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import torch
import torch.nn.functional as F
from torch import nn

from primacy.fields import at_least, finite, in_range, need, positive, setting, widths
from primacy.nn.ensemble import (
    AUTO_DEFAULT,
    PRECISION_HELP,
    Activation,
    EnsembleLinear,
    EnsembleMLP,
    Init,
    Precision,
    init_block_,
)
from primacy.nn.seed_slices import cut_module, join_modules
from primacy.run.schedule import Ratio

__all__ = [
    "STEP_CHUNK",
    "DecayForm",
    "DynamicsConfig",
    "UTDRule",
    "ProbabilisticEnsemble",
    "decayed_layers",
    "form_factor",
    "gaussian_nll",
    "layer_decays",
    "mean_std",
    "member_nll",
    "weight_decay_loss",
]



class DecayForm(str, Enum):
    half = "half"  # c·½Σw² (official MBPO)
    full = "full"  # c·Σw² (the paper's code)


class UTDRule(str, Enum):
    """How ``model.utd_mult`` multiplies the model's training."""

    interval = "interval"  # one training every train_every / utd_mult env steps (the paper's text)
    repeat = "repeat"  # utd_mult trainings back to back every train_every env steps (the paper's code)


@dataclass(frozen=True)
class DynamicsConfig:
    """Probabilistic ensemble dynamics model (``model.*``)."""

    members: int = setting(7, "ensemble size M (paper Table 7: 7)")
    elites: int = setting(5, "members with the lowest holdout MSE used for rollouts (official MBPO: 5)")
    hidden: list[int] = setting([400, 400, 400, 400], "hidden layer widths (paper Table 7: 4x400)")
    act: Activation = setting(Activation.relu, "activation: relu (paper Table 7) | swish (official MBPO) | ...")
    init: Init = setting(Init.trunc_normal, "initialiser: trunc_normal (official MBPO) | uniform (torch default)")
    lr: float = setting(1e-3, "Adam learning rate (official MBPO 1e-3; Table 7's 3e-4 is read as the agent's)")
    weight_decay: list[float] = setting(
        [2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4],
        "L2 coefficient per layer (hidden..., head); the last value repeats if short",
    )
    decay_form: DecayForm = setting(DecayForm.half, "weight-decay term: half = c*0.5*sum(w^2) (official MBPO) | "
                                                    "full = c*sum(w^2) (the paper's code)")
    batch_size: int = setting(256, "minibatch size of model training")
    holdout_ratio: float = setting(0.2, "fraction of the env buffer held out for early stopping")
    holdout_cap: int = setting(5000, "maximum holdout size; 0 = no cap (the paper's code)")
    patience: int = setting(5, "epochs without >improvement on any member before stopping")
    improvement: float = setting(0.01, "relative holdout improvement that counts (1%)")
    max_epochs: int = setting(0, "cap on epochs per training (0 = no cap, official MBPO)")
    max_updates: int = setting(0, "cap on gradient steps per training (0 = no cap)")
    early_stopping: bool = setting(True, "stop on the holdout (patience) and keep each member's best weights "
                                         "(official MBPO); false: train exactly max_updates steps (or max_epochs "
                                         "epochs) and keep the last weights (fixed compute)")
    bootstrap: bool = setting(True, "each member trains on its own bootstrap resample")
    shared_batches: bool = setting(False, "all members train on one shared minibatch order (the paper's code; "
                                          "needs bootstrap=false)")
    score_before: bool = setting(False, "early stopping starts from the holdout MSE of the weights before this "
                                        "training: a member that never improves keeps them (the paper's code)")
    logvar_max_init: float = setting(0.5, "initial learned upper bound of the log-variance")
    logvar_min_init: float = setting(-10.0, "initial learned lower bound of the log-variance")
    logvar_bound_coef: float = setting(0.01, "loss weight on the learned log-variance bounds")
    precision: Precision = setting(Precision.auto, f"{PRECISION_HELP}; the output layer stays fp32{AUTO_DEFAULT}")
    train_every: int = setting(250, "env steps between model trainings at 1x dUTD (paper: 250)")
    utd_mult: float = setting(1.0, "model UTD multiplier of dUTD: trains every train_every/utd_mult steps")
    utd_rule: UTDRule = setting(UTDRule.interval, "how utd_mult multiplies training: interval (one training every "
                                                  "train_every/utd_mult steps: the paper's text) | repeat (utd_mult "
                                                  "trainings back to back every train_every: the paper's code)")

    def __post_init__(self) -> None:
        positive("model.members", self.members)
        need(1 <= self.elites <= self.members,
             f"model.elites must be in [1, model.members={self.members}], got {self.elites}")
        widths("model.hidden", self.hidden)
        positive("model.lr", self.lr)
        need(len(self.weight_decay) >= 1, "model.weight_decay needs at least one value")
        for c in self.weight_decay:
            at_least("model.weight_decay", c, 0.0)
        for name in ("batch_size", "patience", "train_every", "utd_mult"):
            positive(f"model.{name}", getattr(self, name))
        at_least("model.holdout_cap", self.holdout_cap, 0)
        need(not (self.shared_batches and self.bootstrap), "model.shared_batches=true needs model.bootstrap=false")
        in_range("model.holdout_ratio", self.holdout_ratio, 0.0, 0.999999, open_low=True)
        at_least("model.improvement", self.improvement, 0.0)
        at_least("model.max_epochs", self.max_epochs, 0)
        at_least("model.max_updates", self.max_updates, 0)
        need(self.early_stopping or self.max_updates > 0 or self.max_epochs > 0,
             "model.early_stopping=false trains a fixed budget: set model.max_updates or model.max_epochs")
        for name in ("logvar_max_init", "logvar_min_init", "logvar_bound_coef"):
            finite(f"model.{name}", getattr(self, name))
        need(self.logvar_min_init < self.logvar_max_init, "model.logvar_min_init must be below model.logvar_max_init")
        object.__setattr__(self, "utd_rule", UTDRule(self.utd_rule))
        need(self.utd_rule is UTDRule.interval or float(self.utd_mult).is_integer(),
             f"model.utd_rule=repeat trains utd_mult times per event: utd_mult must be a whole number, "
             f"got {self.utd_mult}")

    @property
    def interval(self) -> int:
        """Env steps between model-training events: ``train_every / utd_mult`` rounded (at least 1;
        :attr:`Ratio.period`), or ``train_every`` with ``utd_rule=repeat``."""
        if self.utd_rule is UTDRule.repeat:
            return self.train_every
        return Ratio(self.train_every, self.utd_mult).period

    @property
    def trainings_per_event(self) -> int:
        """Trainings back to back at each event: ``utd_mult`` with ``utd_rule=repeat``, else 1."""
        return int(self.utd_mult) if self.utd_rule is UTDRule.repeat else 1


def mean_std(inputs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-column mean and population std of ``inputs [N, D]``, a std below 1e-12 read as 1 (official MBPO)."""
    std = inputs.std(0, correction=0)
    return inputs.mean(0), torch.where(std < 1e-12, torch.ones_like(std), std)


STEP_CHUNK = 1024
"""States per elite in one batched forward call of :meth:`ProbabilisticEnsemble.step`."""


class ProbabilisticEnsemble(nn.Module):
    """``M`` Gaussian dynamics models ``p(r, Δs | s, a)`` per seed, for ``S`` seeds, on one member axis.

    Every run has a leading seed axis (``seeds=1`` for a single run): seed ``s``'s members are
    members ``s·M … s·M + M − 1`` of :attr:`net`, with its own scaler, log-variance bounds and elites.
    The model knows nothing of its training (``mbpo/trainer.py``).

    Args:
        obs_dim: observation width.
        act_dim: action width.
        cfg: ``members``, ``elites``, ``hidden``, ``act``, ``init``, ``precision``, ``logvar_max_init``
            and ``logvar_min_init`` are read here; the rest by the trainer.
        seeds: ``S``.

    Attributes:
        net: the :class:`EnsembleMLP` of ``S·M`` members, standardised ``obs‖act`` → ``[mean ‖ raw logvar]``.
        max_logvar, min_logvar: learned log-variance bounds, ``[S, 1, 1, 1+obs_dim]`` (each seed's
            broadcasts against its members' ``[M, B, 1+obs_dim]``), shared by a seed's members (official MBPO).
        input_mean, input_std: each seed's input standardiser ``[S, obs_dim+act_dim]`` (:meth:`fit_scaler`).
        elites: long buffer ``[S, cfg.elites]`` of each seed's members used by :meth:`step` (indices
            within the seed), best first once trained.

    Shapes:
        :meth:`forward` of seed ``s`` maps ``obs [M, B, obs_dim]`` (or ``[B, obs_dim]``, broadcast to
        every member) and ``act`` likewise to ``mean, logvar`` of ``[M or E, B, 1+obs_dim]``;
        index 0 of the last axis is the reward, the rest is ``Δobs``. :meth:`predict` without a seed
        takes standardised inputs of every member, ``[S·M, B, in]``.

    Example:
        >>> model = ProbabilisticEnsemble(11, 3, DynamicsConfig(members=7, hidden=[32]))
        >>> model(torch.zeros(10, 11), torch.zeros(10, 3), seed=0)[0].shape
        torch.Size([7, 10, 12])
    """

    def __init__(self, obs_dim: int, act_dim: int, cfg: DynamicsConfig, seeds: int = 1):
        super().__init__()
        if not 1 <= cfg.elites <= cfg.members:
            raise ValueError(f"need 1 <= elites <= members, got elites={cfg.elites}, members={cfg.members}")
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        self.obs_dim, self.act_dim, self.seeds, self.members_per_seed = obs_dim, act_dim, seeds, cfg.members
        self.members = cfg.members * seeds
        self.target_dim = 1 + obs_dim
        in_dim = obs_dim + act_dim
        self.net = EnsembleMLP(self.members, in_dim, cfg.hidden, 2 * self.target_dim, act=cfg.act, init=cfg.init)
        self.precision = cfg.precision
        self._logvar_init = (float(cfg.logvar_max_init), float(cfg.logvar_min_init))
        bounds = (seeds, 1, 1, self.target_dim)  # the leaves broadcast as they are: no view in the gradient's path
        self.max_logvar = nn.Parameter(torch.full(bounds, float(cfg.logvar_max_init)))
        self.min_logvar = nn.Parameter(torch.full(bounds, float(cfg.logvar_min_init)))
        self.input_mean: torch.Tensor  # buffers (typed for the checker)
        self.input_std: torch.Tensor
        self.elites: torch.Tensor
        self.register_buffer("input_mean", torch.zeros(seeds, in_dim))
        self.register_buffer("input_std", torch.ones(seeds, in_dim))
        self.register_buffer("elites", torch.arange(cfg.elites).repeat(seeds, 1))

    def reset_layers(self) -> list[tuple[str, EnsembleLinear]]:
        """The hidden layers of :attr:`net` (what the reset operator counts), input to output."""
        return [(f"net.{name}", layer) for name, layer in self.net.reset_layers()]

    def sample_init(self, generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
        """Initial values of this module's own parameters (the log-variance bounds), for resets."""
        return {"max_logvar": torch.full_like(self.max_logvar, self._logvar_init[0]),
                "min_logvar": torch.full_like(self.min_logvar, self._logvar_init[1])}

    def rows(self, seed: int, members: torch.Tensor | None = None) -> torch.Tensor:
        """Rows of :attr:`net` of seed ``seed``'s ``members`` (indices within the seed; all when ``None``)."""
        m = self.members_per_seed
        own = torch.arange(m, device=self.input_mean.device) if members is None else members
        return own + seed * m

    @torch.no_grad()
    def fit_scaler(self, inputs: torch.Tensor, seed: int) -> None:
        """Set seed ``seed``'s standardiser to the mean/std of ``inputs [N, obs_dim+act_dim]`` (``obs‖act``).

        Population std with the official MBPO floor: a std below 1e-12 becomes 1.
        """
        mean, std = mean_std(inputs)
        self.input_mean[seed].copy_(mean)
        self.input_std[seed].copy_(std)

    def standardise(self, obs: torch.Tensor, act: torch.Tensor, seed: int) -> torch.Tensor:
        """``(obs‖act − mean) / std`` with seed ``seed``'s scaler; a 2-D input is broadcast against a 3-D one."""
        if obs.dim() != act.dim():
            lead = obs.shape[:-1] if obs.dim() > act.dim() else act.shape[:-1]
            obs, act = obs.expand(*lead, obs.shape[-1]), act.expand(*lead, act.shape[-1])
        return (torch.cat([obs, act], dim=-1) - self.input_mean[seed]) / self.input_std[seed]

    def predict(self, x: torch.Tensor, seed: int | None = None, members: torch.Tensor | None = None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """``mean, logvar`` from standardised inputs: of every member for ``x [S·M, B, in]``, or of seed
        ``seed``'s ``members`` (all when ``None``) for ``x [M or E, B, in]`` (or ``[B, in]``).

        The log-variance is soft-clamped between each seed's learned bounds as in official MBPO:
        ``max − softplus(max − l)``, then ``min + softplus(l − min)``.
        """
        rows = None if seed is None else self.rows(seed, members)
        out = self.net.mixed(x, self.precision, rows)  # the output layer in fp32 (its docstring: why)
        mean, logvar = out.split(self.target_dim, dim=-1)
        if seed is None:  # [S·M, B, D] as [S, M, B, D] against each seed's bounds [S, 1, 1, D]
            hi, lo = self.max_logvar, self.min_logvar
            shape, logvar = logvar.shape, logvar.view(self.seeds, self.members_per_seed, *logvar.shape[1:])
        else:
            hi, lo, shape = self.max_logvar[seed], self.min_logvar[seed], None
        logvar = hi - F.softplus(hi - logvar)
        logvar = lo + F.softplus(logvar - lo)
        return mean, logvar if shape is None else logvar.reshape(shape)

    def forward(self, obs: torch.Tensor, act: torch.Tensor, seed: int, members: torch.Tensor | None = None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        return self.predict(self.standardise(obs, act, seed), seed, members)

    @torch.no_grad()
    def step(
        self, obs: torch.Tensor, act: torch.Tensor, generator: torch.Generator | None = None, seed: int = 0
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """One stochastic model step of seed ``seed`` for a batch of states: the rollout transition.

        Each state goes through one elite only (REFERENCE §5: 7-11x faster than running
        every member and picking one). The assignment is *balanced-random*: the ``N``
        states are randomly permuted and dealt round-robin to the ``E`` elites, so every
        state is served by a uniformly random elite (exactly uniform when ``E`` divides
        ``N``) and the group sizes differ by at most one. Official MBPO draws each state's
        elite independently, which gives the same marginal with unequal group sizes. The
        ``E·⌈N/E⌉ − N < E`` padding slots repeat real states and are discarded. States go
        through the network in chunks of :data:`STEP_CHUNK` per elite: 100,000 states at
        once allocate 80 MB activations whose page faults cost more than the matmuls.

        Args:
            obs: ``[N, obs_dim]``.
            act: ``[N, act_dim]``.
            generator: draws the assignment and the Gaussian noise (on its own device).
            seed: whose ensemble steps.

        Returns:
            ``next_obs [N, obs_dim]`` (``obs + Δ``) and ``reward [N]``, both sampled from
            ``N(mean, exp(logvar))`` of the serving elite.
        """
        elites = self.elites[seed]
        n, e = obs.shape[0], elites.numel()
        groups = -(-n // e)
        rng_device = generator.device if generator is not None else obs.device
        perm = torch.randperm(n, generator=generator, device=rng_device).to(obs.device)
        padded = perm[torch.arange(groups * e, device=perm.device) % n]  # repeats cyclically, also when n < E
        slots = padded.view(groups, e).t()  # slots[j] = the states of elite j
        noise = torch.randn(e, groups, self.target_dim, generator=generator, device=rng_device, dtype=obs.dtype)
        sample = noise.to(obs.device)
        for j in range(0, groups, STEP_CHUNK):  # chunks of states; all elites in each call
            cols = slots[:, j : j + STEP_CHUNK]
            mean, logvar = self.predict(self.standardise(obs[cols], act[cols], seed), seed, elites)
            part = sample[:, j : j + STEP_CHUNK]
            part.copy_(torch.addcmul(mean, part, (0.5 * logvar).exp()))
        out = torch.empty(n, self.target_dim, device=obs.device, dtype=sample.dtype)
        out.index_copy_(0, perm, sample.transpose(0, 1).reshape(groups * e, -1)[:n])
        return obs + out[:, 1:], out[:, 0]

    def init_seed(self, s: int, generator: torch.Generator | None = None) -> None:
        """Draw seed ``s``'s initial weights as a one-seed ensemble built now would (``generator`` or the
        global RNG); its bounds, scaler and elites are the constructor's."""
        init_block_(self.net, s, self.members_per_seed, generator)

    # ------------------------------------------------------------------ one seed's checkpoint
    def state_rows(self, key: str) -> int:
        """Members per seed of a ``state_dict`` entry (0: one entry per seed)."""
        return self.members_per_seed if key.startswith("net.") else 0

    def one_seed_shape(self, key: str) -> torch.Size:
        """The shape of a ``state_dict`` entry in one seed's state (the single-run format)."""
        value = dict(self.named_parameters()).get(key)
        value = value if value is not None else dict(self.named_buffers())[key]
        if self.state_rows(key):
            return torch.Size((self.members_per_seed, *value.shape[1:]))
        return torch.Size((self.target_dim,)) if key.endswith("_logvar") else value.shape[1:]

    def seed_state(self, s: int) -> dict[str, torch.Tensor]:
        """Seed ``s``'s part of :meth:`state_dict`, shaped as a one-seed ensemble's of today's single runs
        (bounds ``[1+obs_dim]``, scaler ``[in]``, elites ``[E]``)."""
        return {k: v.reshape(self.one_seed_shape(k)) for k, v in cut_module(self.state_dict(), self.state_rows,
                                                                             s).items()}

    def load_seed_states(self, states: list[dict[str, torch.Tensor]]) -> None:
        """Load one :meth:`seed_state` per seed."""
        if len(states) != self.seeds:
            raise ValueError(f"{len(states)} seed states for an ensemble of {self.seeds} seeds")
        own = self.state_dict()
        shaped = [{k: v.reshape(own[k].shape[1:]) if k.endswith("_logvar") and k in own else v for k, v in st.items()}
                  for st in states]
        self.load_state_dict(join_modules(shaped, self.state_rows))


def member_nll(mean: torch.Tensor, logvar: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Per member ``[M]``: the mean over batch and dims of ``(mean − y)²·exp(−logvar) + logvar``
    (inputs ``[M, B, D]``)."""
    return ((mean - target).square() * torch.exp(-logvar) + logvar).mean(dim=(1, 2))


def gaussian_nll(mean: torch.Tensor, logvar: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Official MBPO's training loss: :func:`member_nll` summed over members (a scalar)."""
    return member_nll(mean, logvar, target).sum()


def layer_decays(weight_decay: Sequence[float], layers: int) -> list[float]:
    """Per-layer L2 coefficients (hidden..., head); the last value repeats when the list is short."""
    if not weight_decay:
        return [0.0] * layers
    return [float(weight_decay[min(i, len(weight_decay) - 1)]) for i in range(layers)]


def decayed_layers(model: ProbabilisticEnsemble) -> list[EnsembleLinear]:
    """The layers whose weights carry the per-layer decay: hidden..., head."""
    return [*model.net.hidden, model.net.head]


def form_factor(form: DecayForm | str) -> float:
    """``½`` for ``half`` (official MBPO), ``1`` for ``full`` (the paper's code)."""
    return 0.5 if DecayForm(form) is DecayForm.half else 1.0


def weight_decay_loss(model: ProbabilisticEnsemble, weight_decay: Sequence[float],
                      form: DecayForm | str = DecayForm.half) -> torch.Tensor:
    """Each seed's ``Σ_layers c_l · ½Σw²`` (``form="half"``; ``c_l·Σw²`` with ``"full"``) over the weights
    (not biases) of every layer of its members, ``[S]`` (official MBPO: 2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4
    for hidden..., head; REFERENCE §2)."""
    layers = decayed_layers(model)
    coefs, f = layer_decays(weight_decay, len(layers)), form_factor(form)
    return sum(f * c * layer.weight.view(model.seeds, -1).square().sum(1) for c, layer in zip(coefs, layers,
                                                                                               strict=True))
