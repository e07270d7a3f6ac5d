"""Training the dynamics ensembles of S seeds at once (issue 12's seed axis for MBPO).

A seed-axis :class:`~primacy.mbpo.dynamics.ProbabilisticEnsemble` (``seeds=S``) holds S
ensembles of ``M`` members as one of ``S·M`` (seed ``s``: members ``s·M … s·M + M − 1``) with
per-seed scalers, log-variance bounds and elites. :func:`train_seed_ensembles` does for each
seed what :func:`~primacy.mbpo.dynamics.train_ensemble` does for one, on the seed's own env
buffer, and draws each seed's split, bootstrap and minibatch orders with the seed's own
generator in the same order a single run draws them. Every epoch is one batched pass over
all ``S·M`` members; early stopping is per seed.

A seed that stops early stops moving: the optimizer is a :class:`~primacy.nn.seed_adam.SeedAdam`,
which steps only the seeds still training, each with its own Adam step counts, so the extra
epochs of the others leave no trace on it (its weights, log-variance bounds, moments and
step counts are what its single training would have left).
"""

from __future__ import annotations

import math

import torch

from primacy.mbpo.dynamics import (
    DynamicsConfig,
    ProbabilisticEnsemble,
    _check_decay,
    _decayed_layers,
    _form_factor,
    _shuffle_rows,
    bootstrap_indices,
    layer_decays,
    make_optimizer,
    train_epoch,
)
from primacy.nn.seed_adam import SeedAdam

__all__ = ["ensemble_rows", "optimizer_rows", "seed_optimizer", "train_seed_ensembles"]


def _split(inputs: torch.Tensor, targets: torch.Tensor, cfg: DynamicsConfig, generator: torch.Generator
           ) -> tuple[torch.Tensor, torch.Tensor]:
    """One seed's holdout and training indices, drawn as ``dynamics._split_and_standardise`` draws them."""
    n = inputs.shape[0]
    n_hold = max(0, min(int(n * cfg.holdout_ratio), cfg.holdout_cap or n, n - 1))
    perm = torch.randperm(n, generator=generator, device=generator.device).to(inputs.device)
    return perm[:n_hold], perm[n_hold:]


def _decay_per_seed(model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> torch.Tensor:
    """Each seed's weight-decay term ``[S]`` (``dynamics.weight_decay_loss`` of its members alone)."""
    layers = _decayed_layers(model)
    coefs, f = layer_decays(cfg.weight_decay, len(layers)), _form_factor(cfg.decay_form)
    per_member = sum(f * c * layer.weight.square().flatten(1).sum(1) for c, layer in zip(coefs, layers, strict=True))
    return per_member.view(model.seeds, -1).sum(1)


def ensemble_rows(key: str, members: int) -> int:
    """Members per seed of a seed-axis ensemble's ``state_dict`` entry (0: one entry per seed)."""
    return members if key.startswith("net.") else 0


def optimizer_rows(model: ProbabilisticEnsemble, optimizer: torch.optim.Optimizer) -> list[int]:
    """Members per seed of each parameter of ``optimizer`` (the order of its state dict's indices)."""
    names = {id(p): k for k, p in model.named_parameters()}
    return [ensemble_rows(names[id(p)], model.members_per_seed) for g in optimizer.param_groups for p in g["params"]]


def seed_optimizer(model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> SeedAdam:
    """The optimizer of a seed-axis ensemble: ``make_optimizer``'s groups, each seed stepped apart."""
    template = make_optimizer(model, cfg)
    return SeedAdam(template, optimizer_rows(model, template), model.seeds)


def _seed_data(model: ProbabilisticEnsemble, data: list[dict[str, torch.Tensor]], cfg: DynamicsConfig,
               generators: list[torch.Generator]) -> tuple:
    """Each seed's split and scaler refit; its standardised training rows at ``s·n`` of one flat tensor,
    its holdout once per member ``[S·M, h, ...]``, and each seed's holdout size."""
    m = model.members_per_seed
    xs_train, ys_train, xs_hold, ys_hold, held = [], [], [], [], []
    for s, (d, gen) in enumerate(zip(data, generators, strict=True)):
        inputs = torch.cat([d["obs"], d["act"]], dim=-1)
        targets = torch.cat([d["rew"].reshape(-1, 1), d["next_obs"] - d["obs"]], dim=-1)
        hold, train = _split(inputs, targets, cfg, gen)
        model.fit_scaler(inputs[train], seed=s)
        x = (inputs - model.input_mean[s]) / model.input_std[s]
        held.append(hold.numel())
        xs_train.append(x[train])
        ys_train.append(targets[train])
        xs_hold.append(x[hold] if hold.numel() else x[train])  # no holdout: the training set stands in
        ys_hold.append(targets[hold] if hold.numel() else targets[train])
    if any(x.shape[0] != xs_train[0].shape[0] for x in xs_train):
        raise ValueError("the seeds' env buffers must hold the same number of transitions")
    return (torch.cat(xs_train), torch.cat(ys_train), torch.stack(xs_hold).repeat_interleave(m, 0),
            torch.stack(ys_hold).repeat_interleave(m, 0), held)


def train_seed_ensembles(model: ProbabilisticEnsemble, optimizer: SeedAdam,
                         data: list[dict[str, torch.Tensor]], cfg: DynamicsConfig,
                         generators: list[torch.Generator]) -> list[dict[str, float]]:
    """Train seed ``s``'s ensemble on ``data[s]`` (``obs``, ``act``, ``rew``, ``next_obs`` of one size
    for every seed) as :func:`~primacy.mbpo.dynamics.train_ensemble` would; one stats dict per seed."""
    _check_decay(optimizer, model, cfg)
    if not isinstance(optimizer, SeedAdam):
        raise ValueError("a seed-axis ensemble trains with a SeedAdam (seed_optimizer), which steps each seed apart")
    s_count, m = model.seeds, model.members_per_seed
    if not s_count or len(data) != s_count or len(generators) != s_count:
        raise ValueError(f"need a seed-axis ensemble and one buffer and generator per seed ({s_count})")
    device = model.input_mean.device
    x_train, y_train, x_hold, y_hold, held = _seed_data(model, data, cfg, generators)
    n = x_train.shape[0] // s_count
    offsets = (torch.arange(s_count, device=device) * n).repeat_interleave(m).unsqueeze(1)  # [S·M, 1]
    idx = [bootstrap_indices(n, m, cfg.bootstrap, g, cfg.shared_batches) for g in generators]

    params = dict(model.net.named_parameters())
    best_params = {k: p.detach().clone() for k, p in params.items()}

    def holdout_mse() -> torch.Tensor:
        with torch.no_grad():
            mean, _ = model.predict(x_hold)
            return (mean - y_hold).square().mean(dim=(1, 2))

    if cfg.score_before:
        best_mse, best_epoch = holdout_mse(), torch.full((s_count * m,), -1.0, device=device)
    else:
        best_mse, best_epoch = torch.full((s_count * m,), math.inf, device=device), torch.zeros(s_count * m,
                                                                                              device=device)
    active, stale = [True] * s_count, [0] * s_count
    epochs, updates = [0] * s_count, [0] * s_count
    losses = [torch.zeros(()) for _ in range(s_count)]
    nlls = [torch.zeros(()) for _ in range(s_count)]
    orders = [None] * s_count
    epoch = done_updates = 0
    while any(active) and (cfg.max_epochs == 0 or epoch < cfg.max_epochs):
        budget = cfg.max_updates - done_updates if cfg.max_updates else -1
        if budget == 0:
            break
        for s in range(s_count):
            if active[s]:  # a stopped seed draws no more (its generator is left where a single run leaves it)
                orders[s] = _shuffle_rows(idx[s], generators[s], cfg.shared_batches).to(device)
        order = torch.cat(orders) + offsets
        loss, nll, done = train_epoch(model, optimizer, x_train, y_train, order, cfg, budget, seeds=s_count)
        with torch.no_grad():
            loss = loss + _decay_per_seed(model, cfg)
        done_updates += done
        mse = holdout_mse()
        mask = torch.tensor(active, device=device).repeat_interleave(m)
        improved = (mse < best_mse * (1.0 - cfg.improvement)) & mask
        members = improved.nonzero().squeeze(1)  # the one host sync per epoch
        if members.numel():
            with torch.no_grad():
                for k, p in params.items():
                    best_params[k].index_copy_(0, members, p.index_select(0, members))
        best_mse = torch.where(improved, mse, best_mse)
        best_epoch = torch.where(improved, float(epoch), best_epoch)
        any_improved = improved.view(s_count, m).any(1).tolist()
        for s in range(s_count):
            if not active[s]:
                continue
            losses[s], nlls[s] = loss[s], nll[s]
            epochs[s], updates[s] = epochs[s] + 1, updates[s] + done
            stale[s] = 0 if any_improved[s] else stale[s] + 1
            if stale[s] >= cfg.patience:
                active[s] = optimizer.active[s] = False
        epoch += 1
    optimizer.active = [True] * s_count
    with torch.no_grad():
        for k, p in params.items():
            p.copy_(best_params[k])
    mse = holdout_mse().view(s_count, m)
    model.elites.copy_(mse.argsort(1)[:, : model.elites.shape[1]])
    return [{"train_loss": float(losses[s]), "train_nll": float(nlls[s]),
             "holdout_mse": float(mse[s][model.elites[s]].mean()), "holdout_mse_all": float(mse[s].mean()),
             "epochs": float(epochs[s]), "updates": float(updates[s]),
             "best_epoch_mean": float(best_epoch.view(s_count, m)[s].mean()),
             "max_logvar": float(model.max_logvar[s].detach().mean()),
             "min_logvar": float(model.min_logvar[s].detach().mean()),
             "train_size": float(n), "holdout_size": float(held[s])} for s in range(s_count)]
