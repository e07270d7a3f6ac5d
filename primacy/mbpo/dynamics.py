"""The probabilistic dynamics ensemble of MBPO and its trainer.

Follows the official MBPO (jannerm/mbpo, REFERENCE.md §2): ``M`` Gaussian members predict
the mean and log-variance of ``[reward, Δobs]`` from standardised ``obs‖act``; the
log-variance is soft-clamped between learned bounds; each training refits the input
scaler, splits off a holdout, trains every member on its own bootstrap resample until no
member improves its holdout MSE, restores each member's best weights and picks the elites.
Everything runs with the member axis of :class:`~primacy.nn.ensemble.EnsembleMLP`: no
Python loop over members anywhere (DESIGN.md, "Vectorised by construction").

One deviation in form, not in effect: the per-layer weight decay ``c_l·½Σw²`` is not
differentiated through the loss; :func:`make_optimizer` gives each layer's weight Adam's
coupled ``weight_decay=c_l``, which adds the same gradient ``c_l·w`` inside the fused step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum

import torch
import torch.nn.functional as F
from torch import nn

from primacy.fields import at_least, finite, in_range, need, positive, setting, widths
from primacy.nn.ensemble import AUTO_DEFAULT, PRECISION_HELP, Activation, EnsembleLinear, EnsembleMLP, Init, Precision
from primacy.nn.step_graph import StepGraph
from primacy.run.schedule import Ratio

__all__ = [
    "STEP_CHUNK",
    "DynamicsConfig",
    "ProbabilisticEnsemble",
    "bootstrap_indices",
    "gaussian_nll",
    "layer_decays",
    "make_optimizer",
    "member_nll",
    "minibatch_step",
    "train_ensemble",
    "train_epoch",
    "weight_decay_loss",
]



class DecayForm(str, Enum):
    half = "half"  # c·½Σw² (official MBPO)
    full = "full"  # c·Σw² (the paper's code)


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
        for name in ("logvar_max_init", "logvar_min_init", "logvar_bound_coef"):
            finite(f"model.{name}", getattr(self, name))
        need(self.logvar_min_init < self.logvar_max_init, "model.logvar_min_init must be below model.logvar_max_init")

    @property
    def interval(self) -> int:
        """Env steps between model trainings: ``train_every / utd_mult`` rounded (at least 1; :attr:`Ratio.period`)."""
        return Ratio(self.train_every, self.utd_mult).period


STEP_CHUNK = 1024
"""States per elite in one batched forward call of :meth:`ProbabilisticEnsemble.step`."""


class ProbabilisticEnsemble(nn.Module):
    """``M`` Gaussian dynamics models ``p(r, Δs | s, a)`` with a member axis.

    Args:
        obs_dim: observation width.
        act_dim: action width.
        cfg: ``members``, ``elites``, ``hidden``, ``act``, ``init``, ``logvar_max_init`` and
            ``logvar_min_init`` are read here; the rest by :func:`train_ensemble`.

    Attributes:
        net: the :class:`EnsembleMLP`, standardised ``obs‖act`` → ``[mean ‖ raw logvar]``.
        max_logvar, min_logvar: learned log-variance bounds, ``[1+obs_dim]``, shared by the
            members (official MBPO).
        input_mean, input_std: the input standardiser (buffers, set by :meth:`fit_scaler`).
        elites: long buffer ``[cfg.elites]`` of the members used by :meth:`step`, best
            first once :func:`train_ensemble` has run.

    Shapes:
        :meth:`forward` maps ``obs [M, B, obs_dim]`` (or ``[B, obs_dim]``, broadcast to every
        member) and ``act`` likewise to ``mean, logvar`` of ``[M or E, B, 1+obs_dim]``;
        index 0 of the last axis is the reward, the rest is ``Δobs``.

    Example:
        >>> model = ProbabilisticEnsemble(11, 3, DynamicsConfig(members=7, hidden=[32]))
        >>> model(torch.zeros(10, 11), torch.zeros(10, 3))[0].shape
        torch.Size([7, 10, 12])
    """

    def __init__(self, obs_dim: int, act_dim: int, cfg: DynamicsConfig, seeds: int = 0):
        super().__init__()
        if not 1 <= cfg.elites <= cfg.members:
            raise ValueError(f"need 1 <= elites <= members, got elites={cfg.elites}, members={cfg.members}")
        if seeds < 0:
            raise ValueError(f"seeds must be >= 0, got {seeds}")
        self.obs_dim, self.act_dim, self.seeds, self.members_per_seed = obs_dim, act_dim, seeds, cfg.members
        self.members = cfg.members * max(seeds, 1)
        self.target_dim = 1 + obs_dim
        in_dim = obs_dim + act_dim
        self.net = EnsembleMLP(self.members, in_dim, cfg.hidden, 2 * self.target_dim, act=cfg.act, init=cfg.init)
        self.precision = cfg.precision
        self._logvar_init = (float(cfg.logvar_max_init), float(cfg.logvar_min_init))
        lead = (seeds,) if seeds else ()
        self.max_logvar = nn.Parameter(torch.full((*lead, self.target_dim), float(cfg.logvar_max_init)))
        self.min_logvar = nn.Parameter(torch.full((*lead, self.target_dim), float(cfg.logvar_min_init)))
        self.register_buffer("input_mean", torch.zeros(*lead, in_dim))
        self.register_buffer("input_std", torch.ones(*lead, in_dim))
        self.register_buffer("elites", torch.arange(cfg.elites).repeat(*lead, 1) if seeds else torch.arange(cfg.elites))

    def reset_layers(self) -> list[tuple[str, EnsembleLinear]]:
        """The hidden layers of :attr:`net` (what the reset operator counts), input to output."""
        return [(f"net.{name}", layer) for name, layer in self.net.reset_layers()]

    def sample_init(self, generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
        """Initial values of this module's own parameters (the log-variance bounds), for resets."""
        return {"max_logvar": torch.full_like(self.max_logvar, self._logvar_init[0]),
                "min_logvar": torch.full_like(self.min_logvar, self._logvar_init[1])}

    @torch.no_grad()
    def fit_scaler(self, inputs: torch.Tensor, seed: int | None = None) -> None:
        """Set the standardiser to the mean/std of ``inputs [N, obs_dim+act_dim]`` (``obs‖act``);
        on a seed axis, that of seed ``seed``.

        Population std with the official MBPO floor: a std below 1e-12 becomes 1.
        """
        std = inputs.std(0, correction=0)
        mean, std = inputs.mean(0), torch.where(std < 1e-12, torch.ones_like(std), std)
        if self.seeds:
            self.input_mean[seed].copy_(mean)
            self.input_std[seed].copy_(std)
        else:
            self.input_mean.copy_(mean)
            self.input_std.copy_(std)

    def standardise(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        """``(obs‖act − mean) / std``; a 2-D input is broadcast against a 3-D one."""
        if self.seeds:
            raise ValueError("a seed-axis ensemble standardises per seed (mbpo/seed_training.py)")
        if obs.dim() != act.dim():
            lead = obs.shape[:-1] if obs.dim() > act.dim() else act.shape[:-1]
            obs, act = obs.expand(*lead, obs.shape[-1]), act.expand(*lead, act.shape[-1])
        return (torch.cat([obs, act], dim=-1) - self.input_mean) / self.input_std

    def predict(self, x: torch.Tensor, members: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """``mean, logvar`` from already standardised inputs ``x [M or E, B, in]`` (or ``[B, in]``).

        The log-variance is soft-clamped as in official MBPO:
        ``max − softplus(max − l)``, then ``min + softplus(l − min)``.
        """
        out = self.net.mixed(x, self.precision, members)  # the output layer in fp32 (its docstring: why)
        mean, logvar = out.split(self.target_dim, dim=-1)
        hi, lo = self.max_logvar, self.min_logvar
        if self.seeds:  # each member its seed's bounds; a seed axis predicts with all S·M members
            hi, lo = (b.repeat_interleave(self.members_per_seed, 0).unsqueeze(1) for b in (hi, lo))
        logvar = hi - F.softplus(hi - logvar)
        logvar = lo + F.softplus(logvar - lo)
        return mean, logvar

    def forward(
        self, obs: torch.Tensor, act: torch.Tensor, members: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        return self.predict(self.standardise(obs, act), members)

    @torch.no_grad()
    def step(
        self, obs: torch.Tensor, act: torch.Tensor, generator: torch.Generator | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """One stochastic model step for a batch of states: the rollout transition.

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

        Returns:
            ``next_obs [N, obs_dim]`` (``obs + Δ``) and ``reward [N]``, both sampled from
            ``N(mean, exp(logvar))`` of the serving elite.
        """
        if self.seeds:
            raise ValueError("a seed-axis ensemble rolls out per seed, with each seed's own ensemble")
        n, e = obs.shape[0], self.elites.numel()
        groups = -(-n // e)
        rng_device = generator.device if generator is not None else obs.device
        perm = torch.randperm(n, generator=generator, device=rng_device).to(obs.device)
        padded = perm[torch.arange(groups * e, device=perm.device) % n]  # repeats cyclically, also when n < E
        slots = padded.view(groups, e).t()  # slots[j] = the states of elite j
        noise = torch.randn(e, groups, self.target_dim, generator=generator, device=rng_device, dtype=obs.dtype)
        sample = noise.to(obs.device)
        for j in range(0, groups, STEP_CHUNK):  # chunks of states; all elites in each call
            cols = slots[:, j : j + STEP_CHUNK]
            mean, logvar = self.predict(self.standardise(obs[cols], act[cols]), self.elites)
            part = sample[:, j : j + STEP_CHUNK]
            part.copy_(torch.addcmul(mean, part, (0.5 * logvar).exp()))
        out = torch.empty(n, self.target_dim, device=obs.device, dtype=sample.dtype)
        out.index_copy_(0, perm, sample.transpose(0, 1).reshape(groups * e, -1)[:n])
        return obs + out[:, 1:], out[:, 0]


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


def _decayed_layers(model: ProbabilisticEnsemble) -> list[EnsembleLinear]:
    return [*model.net.hidden, model.net.head]


def _form_factor(form: DecayForm | str) -> float:
    return 0.5 if DecayForm(form) is DecayForm.half else 1.0


def weight_decay_loss(model: ProbabilisticEnsemble, weight_decay: Sequence[float],
                      form: DecayForm | str = DecayForm.half) -> torch.Tensor:
    """``Σ_layers c_l · ½Σw²`` (``form="half"``; ``c_l·Σw²`` with ``"full"``) over the weights (not
    biases) of every layer, all members (official MBPO: 2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4 for
    hidden..., head; REFERENCE §2)."""
    layers = _decayed_layers(model)
    coefs, f = layer_decays(weight_decay, len(layers)), _form_factor(form)
    return sum(f * c * layer.weight.square().sum() for c, layer in zip(coefs, layers, strict=True))


def _group_decays(cfg: DynamicsConfig, layers: int) -> list[float]:
    """Adam's coupled ``weight_decay`` per layer: the gradient of the decay term is ``2·f·c_l·w``."""
    return [2.0 * _form_factor(cfg.decay_form) * c for c in layer_decays(cfg.weight_decay, layers)]


def make_optimizer(model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> torch.optim.Adam:
    """Adam over all of ``model``'s parameters with ``lr=cfg.lr``, fused where the device allows.

    The per-layer weight decay lives here. Each layer's weight sits in a parameter group
    whose (coupled, L2) ``weight_decay`` is its coefficient ``c_l`` (``2·c_l`` with
    ``decay_form=full``). Adam then adds ``c_l·w`` to the gradient, exactly the gradient of the
    ``c_l·½Σw²`` term that official MBPO adds to its loss (:func:`weight_decay_loss`; of ``c_l·Σw²``
    with ``full``, the paper's code), but inside the fused kernel: about 10% more train
    steps/s than autograd through the term (7×4×200, 2 threads). Biases and the log-variance
    bounds are not decayed.
    """
    layers = _decayed_layers(model)
    by_coef: dict[float, list[nn.Parameter]] = {}
    for c, layer in zip(_group_decays(cfg, len(layers)), layers, strict=True):
        by_coef.setdefault(c, []).append(layer.weight)
    decayed = {id(layer.weight) for layer in layers}
    rest = [p for p in model.parameters() if id(p) not in decayed]
    groups = [{"params": ps, "weight_decay": c} for c, ps in by_coef.items()] + [{"params": rest, "weight_decay": 0.0}]
    try:
        return torch.optim.Adam(groups, lr=cfg.lr, fused=True)
    except (RuntimeError, ValueError):
        return torch.optim.Adam(groups, lr=cfg.lr)


def _check_decay(optimizer: torch.optim.Optimizer, model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> None:
    """Refuse an optimizer that would silently drop (or decouple) the per-layer weight decay."""
    group_of = {id(p): g for g in optimizer.param_groups for p in g["params"]}
    layers = _decayed_layers(model)
    for c, layer in zip(_group_decays(cfg, len(layers)), layers, strict=True):
        g = group_of.get(id(layer.weight))
        if g is None or g.get("weight_decay") != c or g.get("decoupled_weight_decay", False):
            raise ValueError("the optimizer does not apply model.weight_decay per layer: build it with make_optimizer")


def bootstrap_indices(n: int, members: int, bootstrap: bool, generator: torch.Generator,
                      shared: bool = False) -> torch.Tensor:
    """Each member's training indices ``[members, n]`` into a set of ``n`` samples.

    ``bootstrap=True``: each member its own resample with replacement (official MBPO);
    ``False``: each member its own permutation of the whole set; ``shared``: one permutation
    for all members (the paper's code).
    """
    if bootstrap:
        return torch.randint(n, (members, n), generator=generator, device=generator.device)
    return _shuffle_rows(torch.arange(n, device=generator.device).expand(members, n), generator, shared)


def _shuffle_rows(idx: torch.Tensor, generator: torch.Generator, shared: bool = False) -> torch.Tensor:
    """Each row in its own random order, or (``shared``) all rows in one order."""
    shape = (1, idx.shape[1]) if shared else idx.shape
    keys = torch.rand(shape, generator=generator, device=generator.device).expand(idx.shape)
    return idx.gather(1, keys.argsort(dim=1).to(idx.device))


@torch.no_grad()
def _holdout_mse(model: ProbabilisticEnsemble, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Per-member MSE of the predicted mean on standardised inputs ``x [B, in]``: ``[M]``."""
    mean, _ = model.predict(x)
    return (mean - y).square().mean(dim=(1, 2))


def _split_and_standardise(
    model: ProbabilisticEnsemble,
    obs: torch.Tensor,
    act: torch.Tensor,
    rew: torch.Tensor,
    next_obs: torch.Tensor,
    cfg: DynamicsConfig,
    generator: torch.Generator,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Random holdout split, scaler refit on the training part, standardised inputs and targets."""
    inputs = torch.cat([obs, act], dim=-1)
    targets = torch.cat([rew.reshape(-1, 1), next_obs - obs], dim=-1)
    n = inputs.shape[0]
    cap = cfg.holdout_cap or n
    n_hold = max(0, min(int(n * cfg.holdout_ratio), cap, n - 1))
    perm = torch.randperm(n, generator=generator, device=generator.device).to(inputs.device)
    hold, train = perm[:n_hold], perm[n_hold:]
    model.fit_scaler(inputs[train])
    with torch.no_grad():
        x = (inputs - model.input_mean) / model.input_std
    x_train, y_train = x[train], targets[train]
    if n_hold == 0:
        return x_train, y_train, x_train, y_train
    return x_train, y_train, x[hold], targets[hold]


def minibatch_step(model: ProbabilisticEnsemble, optimizer: torch.optim.Optimizer, cfg: DynamicsConfig,
                   seeds: int = 0) -> Callable[..., dict[str, torch.Tensor]]:
    """The model iteration: ``step(x=[M, B, in], y=[M, B, out])`` takes one Adam step on every
    member's minibatch and returns its detached ``loss`` (without the weight decay) and ``nll``;
    with ``seeds`` each seed's own, ``[S]``, while the step takes the sum of the seeds' losses.
    Free of host syncs, so a :class:`~primacy.nn.step_graph.StepGraph` can capture it."""

    def step(x: torch.Tensor, y: torch.Tensor) -> dict[str, torch.Tensor]:
        per_member = member_nll(*model.predict(x), y)
        nll = per_member.view(seeds, -1).sum(1) if seeds else per_member.sum()
        bounds = model.max_logvar.sum(-1) - model.min_logvar.sum(-1)  # [S] with seeds
        loss = nll + cfg.logvar_bound_coef * bounds  # + the weight decay, applied by the optimizer
        optimizer.zero_grad(set_to_none=True)
        (loss.sum() if seeds else loss).backward()
        optimizer.step()
        return {"loss": loss.detach(), "nll": nll.detach()}

    return step


def train_epoch(
    model: ProbabilisticEnsemble,
    optimizer: torch.optim.Optimizer,
    x: torch.Tensor,
    y: torch.Tensor,
    order: torch.Tensor,
    cfg: DynamicsConfig,
    budget: int,
    seeds: int = 0,
    graph: StepGraph | None = None,
) -> tuple[torch.Tensor, torch.Tensor, int]:
    """One training epoch of :func:`train_ensemble`: a pass over ``order [M, N]`` (each member's
    own index order) in minibatches of ``cfg.batch_size``, at most ``budget`` updates (-1: no
    cap). Returns the mean loss without the weight decay and the mean NLL
    (tensors, no host sync) and the number of updates; with ``seeds`` (a seed-axis ensemble)
    each seed's own, ``[S]`` (see :func:`minibatch_step`). ``graph`` (a :class:`StepGraph` of this
    model's :func:`minibatch_step`) takes the full minibatches; a shorter last one runs eagerly."""
    eager = minibatch_step(model, optimizer, cfg, seeds)
    loss_sum = nll_sum = torch.zeros(seeds or (), device=x.device)
    done = 0
    for start in range(0, order.shape[1], cfg.batch_size):
        if done == budget:
            break
        rows = order[:, start : start + cfg.batch_size]
        step = graph if graph is not None and rows.shape[1] == cfg.batch_size else eager
        out = step(x=x[rows], y=y[rows])
        loss_sum, nll_sum, done = loss_sum + out["loss"], nll_sum + out["nll"], done + 1
    return loss_sum / done, nll_sum / done, done


def train_ensemble(
    model: ProbabilisticEnsemble,
    optimizer: torch.optim.Optimizer,
    obs: torch.Tensor,
    act: torch.Tensor,
    rew: torch.Tensor,
    next_obs: torch.Tensor,
    cfg: DynamicsConfig,
    generator: torch.Generator,
    on_epoch: Callable[[int, torch.Tensor], None] | None = None,
    graph: StepGraph | None = None,
) -> dict[str, float]:
    """Train ``model`` on the env buffer as official MBPO does at each model-training event.

    1. Split off a random holdout of ``min(int(N·holdout_ratio), holdout_cap)`` samples and
       refit the scaler on the training part (official MBPO fits it after the split).
    2. Give each member its own bootstrap resample (:func:`bootstrap_indices`), reshuffled
       per member every epoch; each minibatch has ``batch_size`` own indices per member and
       all members take one vectorised Adam step on ``gaussian_nll + weight_decay_loss +
       logvar_bound_coef·(Σmax_logvar − Σmin_logvar)`` (the decay's gradient is added by
       the optimizer's per-layer groups, see :func:`make_optimizer`).
    3. After each epoch, compute the holdout MSE per member; a member whose MSE drops by
       more than ``improvement`` (relative) snapshots its weights. Stop after ``patience``
       consecutive epochs in which no member improved (official MBPO's check is ``>5``,
       i.e. one epoch later), or at the ``max_epochs`` / ``max_updates`` caps when nonzero.
    4. Restore every member's snapshot (the member slice of every parameter of ``net``;
       the shared log-variance bounds stay as trained, as in official MBPO) and set
       ``model.elites`` to the ``cfg.elites`` members with the lowest holdout MSE.

    With ``holdout_ratio`` 0 (or a buffer too small for one holdout sample), the training
    set stands in for the holdout.

    Args:
        obs, act, rew, next_obs: the env buffer, ``[N, obs_dim]``, ``[N, act_dim]``, ``[N]``
            and ``[N, obs_dim]``, on the model's device.
        optimizer: from :func:`make_optimizer` (its state carries over between calls).
            One whose groups do not carry the per-layer decay raises ``ValueError``.
        generator: draws the split, the bootstrap and the minibatches.
        on_epoch: test hook, called as ``on_epoch(epoch, holdout_mse [M])`` after each epoch.
        graph: a :class:`StepGraph` of :func:`minibatch_step` on this model and optimizer: on
            CUDA the full minibatches replay from a CUDA graph.

    Returns:
        ``train_loss`` (mean loss of the last epoch, its decay term taken at the epoch's
        end), ``train_nll``, ``holdout_mse`` (mean
        over the elites), ``holdout_mse_all`` (mean over members), ``epochs``, ``updates``,
        ``best_epoch_mean`` (members' mean snapshot epoch), ``max_logvar``/``min_logvar``
        (means), ``train_size``, ``holdout_size`` and ``seconds``.
    """
    start = time.perf_counter()
    _check_decay(optimizer, model, cfg)
    x_train, y_train, x_hold, y_hold = _split_and_standardise(model, obs, act, rew, next_obs, cfg, generator)
    m, device = model.members, x_train.device
    idx = bootstrap_indices(x_train.shape[0], m, cfg.bootstrap, generator, cfg.shared_batches)
    params = dict(model.net.named_parameters())
    best_params = {k: p.detach().clone() for k, p in params.items()}
    if cfg.score_before:  # the weights before training are the first candidate (the paper's code)
        best_mse, best_epoch = _holdout_mse(model, x_hold, y_hold), torch.full((m,), -1.0, device=device)
    else:
        best_mse, best_epoch = torch.full((m,), math.inf, device=device), torch.zeros(m, device=device)
    epoch = updates = stale = 0
    train_loss = train_nll = torch.zeros((), device=device)
    while (cfg.max_epochs == 0 or epoch < cfg.max_epochs) and stale < cfg.patience:
        budget = cfg.max_updates - updates if cfg.max_updates else -1
        if budget == 0:
            break
        order = _shuffle_rows(idx, generator, cfg.shared_batches).to(device)
        train_loss, train_nll, done = train_epoch(model, optimizer, x_train, y_train, order, cfg, budget,
                                                    graph=graph)
        with torch.no_grad():
            train_loss = train_loss + weight_decay_loss(model, cfg.weight_decay, cfg.decay_form)
        updates += done
        mse = _holdout_mse(model, x_hold, y_hold)
        if on_epoch is not None:
            on_epoch(epoch, mse)
        improved = mse < best_mse * (1.0 - cfg.improvement)
        members = improved.nonzero().squeeze(1)  # the one host sync per epoch
        if members.numel():  # snapshot the improved members' slices of every parameter, and only those
            with torch.no_grad():
                for k, p in params.items():
                    best_params[k].index_copy_(0, members, p.index_select(0, members))
        best_mse = torch.where(improved, mse, best_mse)
        best_epoch = torch.where(improved, float(epoch), best_epoch)
        stale = 0 if members.numel() else stale + 1
        epoch += 1

    with torch.no_grad():
        for k, p in params.items():
            p.copy_(best_params[k])
    mse = _holdout_mse(model, x_hold, y_hold)
    model.elites.copy_(mse.argsort()[: model.elites.numel()])
    return {
        "train_loss": float(train_loss),
        "train_nll": float(train_nll),
        "holdout_mse": float(mse[model.elites].mean()),
        "holdout_mse_all": float(mse.mean()),
        "epochs": float(epoch),
        "updates": float(updates),
        "best_epoch_mean": float(best_epoch.mean()),
        "max_logvar": float(model.max_logvar.detach().mean()),
        "min_logvar": float(model.min_logvar.detach().mean()),
        "train_size": float(x_train.shape[0]),
        "holdout_size": float(x_hold.shape[0] if x_hold is not x_train else 0),
        "seconds": time.perf_counter() - start,
    }
