"""Training the dynamics ensembles of S seeds (S = 1 for a single run) as official MBPO trains one.

The model knows nothing of its training (``mbpo/dynamics.py``); this module is the one trainer.
At each model-training event, for each seed ``s`` on its own env buffer and generator, in the
order a single run draws them (official MBPO, REFERENCE §2):

1. split off a random holdout of ``min(int(N·holdout_ratio), holdout_cap)`` samples and refit
   the seed's scaler on the training part (official MBPO fits it after the split);
2. give each member its own bootstrap resample (:func:`bootstrap_indices`), reshuffled per
   member every epoch; each minibatch has ``batch_size`` own indices per member and all ``S·M``
   members take one vectorised Adam step on ``gaussian_nll + weight_decay_loss +
   logvar_bound_coef·(Σmax_logvar − Σmin_logvar)`` (the decay's gradient is added by the
   optimizer's per-layer groups, see :func:`make_optimizer`);
3. after each epoch, compute the holdout MSE per member; a member whose MSE drops by more than
   ``improvement`` (relative) snapshots its weights. A seed stops after ``patience`` consecutive
   epochs in which none of its members improved (official MBPO's check is ``>5``, i.e. one epoch
   later), or at the ``max_epochs`` / ``max_updates`` caps when nonzero;
4. restore every member's snapshot (the seed's log-variance bounds stay as trained, as in
   official MBPO) and set the seed's elites to its ``cfg.elites`` members of lowest holdout MSE.

With ``early_stopping=false`` (a fixed-compute control) steps 3–4 neither stop a seed nor restore a
snapshot: every training takes exactly ``max_updates`` gradient steps (or ``max_epochs`` epochs) and keeps
the weights it ends with; the elites are still its members of lowest holdout MSE.

A seed that stops early stops moving: the optimizer is a :class:`~primacy.nn.seed_adam.SeedAdam`,
which steps only the seeds still training, each with its own Adam step counts, so the extra
epochs of the others leave no trace on it. Every reduction has the seed axis in front, so at
``S = 1`` it is a dimension of size one.

One deviation in form, not in effect: the per-layer weight decay ``c_l·½Σw²`` is not
differentiated through the loss; :func:`make_optimizer` gives each layer's weight Adam's
coupled ``weight_decay=c_l``, which adds the same gradient ``c_l·w`` inside the fused step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import torch

from primacy.mbpo.dynamics import (
    DynamicsConfig,
    ProbabilisticEnsemble,
    decayed_layers,
    form_factor,
    layer_decays,
    member_nll,
    weight_decay_loss,
)
from primacy.nn.seed_adam import SeedAdam
from primacy.nn.step_graph import StepGraph

__all__ = ["bootstrap_indices", "holdout_split", "make_optimizer", "minibatch_step", "shuffle_rows", "train_ensemble",
           "train_epoch"]

Batch = dict[str, torch.Tensor]


def _group_decays(cfg: DynamicsConfig, layers: int) -> list[float]:
    """Adam's coupled ``weight_decay`` per layer: the gradient of the decay term is ``2·f·c_l·w``."""
    return [2.0 * form_factor(cfg.decay_form) * c for c in layer_decays(cfg.weight_decay, layers)]


def _adam_groups(model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> torch.optim.Adam:
    layers = decayed_layers(model)
    by_coef: dict[float, list[torch.nn.Parameter]] = {}
    for c, layer in zip(_group_decays(cfg, len(layers)), layers, strict=True):
        by_coef.setdefault(c, []).append(layer.weight)
    decayed = {id(layer.weight) for layer in layers}
    rest = [p for p in model.parameters() if id(p) not in decayed]
    groups = [{"params": ps, "weight_decay": c} for c, ps in by_coef.items()] + [{"params": rest, "weight_decay": 0.0}]
    try:
        return torch.optim.Adam(groups, lr=cfg.lr, fused=True)
    except (RuntimeError, ValueError):
        return torch.optim.Adam(groups, lr=cfg.lr)


def make_optimizer(model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> SeedAdam:
    """Adam over all of ``model``'s parameters with ``lr=cfg.lr``, fused where the device allows, each
    seed stepped apart (:class:`~primacy.nn.seed_adam.SeedAdam`).

    The per-layer weight decay lives here. Each layer's weight sits in a parameter group
    whose (coupled, L2) ``weight_decay`` is its coefficient ``c_l`` (``2·c_l`` with
    ``decay_form=full``). Adam then adds ``c_l·w`` to the gradient, exactly the gradient of the
    ``c_l·½Σw²`` term that official MBPO adds to its loss (:func:`weight_decay_loss`; of ``c_l·Σw²``
    with ``full``, the paper's code), but inside the fused kernel: about 10% more train
    steps/s than autograd through the term (7×4×200, 2 threads). Biases and the log-variance
    bounds are not decayed. A seed's state is a ``torch.optim.Adam`` state dict
    (``SeedAdam.seed_state``), the format of single runs' checkpoints.
    """
    template = _adam_groups(model, cfg)
    names = {id(p): k for k, p in model.named_parameters()}
    keys = [names[id(p)] for g in template.param_groups for p in g["params"]]
    return SeedAdam(template, [model.state_rows(k) for k in keys], model.seeds,
                    shapes=[model.one_seed_shape(k) for k in keys])


def _check_decay(optimizer: SeedAdam, model: ProbabilisticEnsemble, cfg: DynamicsConfig) -> None:
    """Refuse an optimizer that would silently drop (or decouple) the per-layer weight decay."""
    if not isinstance(optimizer, SeedAdam):
        raise ValueError("the ensemble trains with make_optimizer's SeedAdam, which steps each seed apart")
    group_of = {id(p): g for g in optimizer.param_groups for p in g["params"]}
    layers = decayed_layers(model)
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
    return shuffle_rows(torch.arange(n, device=generator.device).expand(members, n), generator, shared)


def shuffle_rows(idx: torch.Tensor, generator: torch.Generator, shared: bool = False) -> torch.Tensor:
    """Each row in its own random order, or (``shared``) all rows in one order."""
    shape = (1, idx.shape[1]) if shared else idx.shape
    keys = torch.rand(shape, generator=generator, device=generator.device).expand(idx.shape)
    return idx.gather(1, keys.argsort(dim=1).to(idx.device))


def minibatch_step(model: ProbabilisticEnsemble, optimizer: SeedAdam, cfg: DynamicsConfig
                   ) -> Callable[..., dict[str, torch.Tensor]]:
    """The model iteration: ``step(x=[S·M, B, in], y=[S·M, B, out])`` takes one Adam step on every
    member's minibatch and returns each seed's detached ``loss`` (without the weight decay) and ``nll``,
    ``[S]``; the step takes the sum of the seeds' losses. Free of host syncs, so a
    :class:`~primacy.nn.step_graph.StepGraph` can capture it."""

    def step(x: torch.Tensor, y: torch.Tensor) -> dict[str, torch.Tensor]:
        nll = member_nll(*model.predict(x), y).view(model.seeds, -1).sum(1)
        bounds = model.max_logvar.sum((1, 2, 3)) - model.min_logvar.sum((1, 2, 3))  # [S]
        loss = nll + cfg.logvar_bound_coef * bounds  # + the weight decay, applied by the optimizer
        optimizer.zero_grad(set_to_none=True)
        loss.sum().backward()
        optimizer.step()
        return {"loss": loss.detach(), "nll": nll.detach()}

    return step


def train_epoch(model: ProbabilisticEnsemble, optimizer: SeedAdam, x: torch.Tensor, y: torch.Tensor,
                order: torch.Tensor, cfg: DynamicsConfig, budget: int, graph: StepGraph | None = None
                ) -> tuple[torch.Tensor, torch.Tensor, int]:
    """One epoch of :func:`train_ensemble`: a pass over ``order [S·M, N]`` (each member's own index order
    into ``x``, ``y``), at most ``budget`` updates (-1: no cap). Returns each seed's mean loss without the
    weight decay and mean NLL (``[S]`` tensors, no host sync) and the number of updates. ``graph`` (a
    :class:`StepGraph` of this model's :func:`minibatch_step`) takes the full minibatches; a shorter
    last one runs eagerly."""
    eager = minibatch_step(model, optimizer, cfg)
    loss_sum = nll_sum = torch.zeros(model.seeds, device=x.device)
    done = 0
    for start in range(0, order.shape[1], cfg.batch_size):
        if done == budget:
            break
        rows = order[:, start : start + cfg.batch_size]
        step = graph if graph is not None and rows.shape[1] == cfg.batch_size else eager
        out = step(x=x[rows], y=y[rows])
        loss_sum, nll_sum, done = loss_sum + out["loss"], nll_sum + out["nll"], done + 1
    return loss_sum / done, nll_sum / done, done


def holdout_split(n: int, cfg: DynamicsConfig, generator: torch.Generator, device: torch.device
           ) -> tuple[torch.Tensor, torch.Tensor]:
    """A seed's random holdout and training indices: ``min(int(n·holdout_ratio), holdout_cap)`` held out
    (at least one left to train on)."""
    n_hold = max(0, min(int(n * cfg.holdout_ratio), cfg.holdout_cap or n, n - 1))
    perm = torch.randperm(n, generator=generator, device=generator.device).to(device)
    return perm[:n_hold], perm[n_hold:]


def _seed_data(model: ProbabilisticEnsemble, data: list[Batch], cfg: DynamicsConfig,
               generators: list[torch.Generator]
               ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, list[int]]:
    """Each seed's split and scaler refit: its standardised training rows at ``s·n`` of one flat tensor,
    its holdout once per member ``[S·M, h, ...]`` (no holdout: the training set stands in), and each
    seed's holdout size ``[S]``."""
    m = model.members_per_seed
    xs_train, ys_train, xs_hold, ys_hold, held = [], [], [], [], []
    for s, (d, gen) in enumerate(zip(data, generators, strict=True)):
        inputs = torch.cat([d["obs"], d["act"]], dim=-1)
        targets = torch.cat([d["rew"].reshape(-1, 1), d["next_obs"] - d["obs"]], dim=-1)
        hold, train = holdout_split(inputs.shape[0], cfg, gen, inputs.device)
        model.fit_scaler(inputs[train], seed=s)
        with torch.no_grad():
            x = (inputs - model.input_mean[s]) / model.input_std[s]
        held.append(hold.numel())
        xs_train.append(x[train])
        ys_train.append(targets[train])
        xs_hold.append(x[hold] if hold.numel() else x[train])
        ys_hold.append(targets[hold] if hold.numel() else targets[train])
    if any(x.shape[0] != xs_train[0].shape[0] for x in xs_train):
        raise ValueError("the seeds' env buffers must hold the same number of transitions")

    def per_member(xs: list[torch.Tensor]) -> torch.Tensor:
        stacked = torch.stack(xs)  # [S, h, ...], then every member of seed s its seed's holdout
        return stacked.unsqueeze(1).expand(len(xs), m, *stacked.shape[1:]).reshape(len(xs) * m, *stacked.shape[1:])

    return torch.cat(xs_train), torch.cat(ys_train), per_member(xs_hold), per_member(ys_hold), held


def _keep_weights(params: dict[str, torch.nn.Parameter], best: dict[str, torch.Tensor], best_epoch: torch.Tensor,
                  cfg: DynamicsConfig, last_epoch: int) -> None:
    """The weights a training ends with: each member's best-holdout snapshot (early stopping), or the last
    weights of a fixed budget (its kept epoch the last one)."""
    if cfg.early_stopping:
        with torch.no_grad():
            for k, p in params.items():
                p.copy_(best[k])
    else:
        best_epoch.fill_(float(last_epoch))


def train_ensemble(model: ProbabilisticEnsemble, optimizer: SeedAdam, data: list[Batch], cfg: DynamicsConfig,
                   generators: list[torch.Generator], on_epoch: Callable[[int, torch.Tensor], None] | None = None,
                   graph: StepGraph | None = None) -> list[dict[str, float]]:
    """Train seed ``s``'s ensemble on its env buffer ``data[s]`` as official MBPO does at each model-training
    event (the module docstring); ``generators[s]`` draws its split, bootstrap and minibatches.

    Args:
        model: the seeds' ensembles (``S`` = ``len(data)``).
        optimizer: from :func:`make_optimizer` (its state carries over between calls). One whose groups
            do not carry the per-layer decay raises ``ValueError``.
        data: per seed, ``obs [N, obs_dim]``, ``act [N, act_dim]``, ``rew [N]`` and ``next_obs [N, obs_dim]``
            on the model's device, ``N`` the same for every seed.
        on_epoch: test hook, called as ``on_epoch(epoch, holdout_mse [S·M])`` after each epoch.
        graph: a :class:`StepGraph` of :func:`minibatch_step` on this model and optimizer: on CUDA the full
            minibatches replay from a CUDA graph while every seed trains.

    Returns:
        Per seed: ``train_loss`` (mean loss of its last epoch, its decay term taken at the epoch's end),
        ``train_nll``, ``holdout_mse`` (mean over the elites), ``holdout_mse_all`` (mean over members),
        ``epochs``, ``updates``, ``best_epoch_mean`` (members' mean snapshot epoch), ``max_logvar``/
        ``min_logvar`` (means), ``train_size``, ``holdout_size`` and ``seconds`` (of the whole call).
    """
    start = time.perf_counter()
    _check_decay(optimizer, model, cfg)
    s_count, m = model.seeds, model.members_per_seed
    if len(data) != s_count or len(generators) != s_count:
        raise ValueError(f"need one buffer and one generator per seed ({s_count})")
    x_train, y_train, x_hold, y_hold, held = _seed_data(model, data, cfg, generators)
    device = x_train.device
    n = x_train.shape[0] // s_count
    offsets = (torch.arange(s_count, device=device) * n).repeat_interleave(m).unsqueeze(1)  # [S·M, 1]
    idx = [bootstrap_indices(n, m, cfg.bootstrap, g, cfg.shared_batches) for g in generators]
    params = dict(model.net.named_parameters())
    best_params = {k: p.detach().clone() for k, p in params.items()}

    def holdout_mse() -> torch.Tensor:
        with torch.no_grad():
            mean, _ = model.predict(x_hold)
            return (mean - y_hold).square().mean(dim=(1, 2))

    if cfg.score_before:  # the weights before training are the first candidate (the paper's code)
        best_mse, best_epoch = holdout_mse(), torch.full((s_count * m,), -1.0, device=device)
    else:
        best_mse, best_epoch = torch.full((s_count * m,), math.inf, device=device), torch.zeros(s_count * m,
                                                                                              device=device)
    active, stale = [True] * s_count, [0] * s_count
    epochs, updates = [0] * s_count, [0] * s_count
    losses = nlls = torch.zeros(s_count, device=device)
    orders: list[torch.Tensor] = [torch.empty(0)] * s_count
    epoch = done_updates = 0
    try:
        while any(active) and (cfg.max_epochs == 0 or epoch < cfg.max_epochs):
            budget = cfg.max_updates - done_updates if cfg.max_updates else -1
            if budget == 0:
                break
            for s in range(s_count):
                if active[s]:  # a stopped seed draws no more (its generator is left where a single run leaves it)
                    orders[s] = shuffle_rows(idx[s], generators[s], cfg.shared_batches).to(device)
            order = torch.cat(orders) + offsets
            loss, nll, done = train_epoch(model, optimizer, x_train, y_train, order, cfg, budget,
                                          graph if all(active) else None)
            with torch.no_grad():
                loss = loss + weight_decay_loss(model, cfg.weight_decay, cfg.decay_form)
            done_updates += done
            mse = holdout_mse()
            if on_epoch is not None:
                on_epoch(epoch, mse)
            mask = torch.tensor(active, device=device).repeat_interleave(m)
            improved = (mse < best_mse * (1.0 - cfg.improvement)) & mask
            members = improved.nonzero().squeeze(1)  # the one host sync per epoch
            if members.numel():  # snapshot the improved members' slices of every parameter, and only those
                with torch.no_grad():
                    for k, p in params.items():
                        best_params[k].index_copy_(0, members, p.index_select(0, members))
            best_mse = torch.where(improved, mse, best_mse)
            best_epoch = torch.where(improved, float(epoch), best_epoch)
            any_improved = improved.view(s_count, m).any(1).tolist()
            live = torch.tensor(active, device=device)
            losses, nlls = torch.where(live, loss, losses), torch.where(live, nll, nlls)
            for s in range(s_count):
                if not active[s]:
                    continue
                epochs[s], updates[s] = epochs[s] + 1, updates[s] + done
                stale[s] = 0 if any_improved[s] else stale[s] + 1
                if stale[s] >= cfg.patience and cfg.early_stopping:
                    active[s] = optimizer.active[s] = False
            epoch += 1
    finally:
        optimizer.active = [True] * s_count
    _keep_weights(params, best_params, best_epoch, cfg, epoch - 1)
    mse = holdout_mse().view(s_count, m)
    model.elites.copy_(mse.argsort(1)[:, : model.elites.shape[1]])
    seconds = time.perf_counter() - start
    return [{"train_loss": float(losses[s]), "train_nll": float(nlls[s]),
             "holdout_mse": float(mse[s][model.elites[s]].mean()), "holdout_mse_all": float(mse[s].mean()),
             "epochs": float(epochs[s]), "updates": float(updates[s]),
             "best_epoch_mean": float(best_epoch.view(s_count, m)[s].mean()),
             "max_logvar": float(model.max_logvar[s].detach().mean()),
             "min_logvar": float(model.min_logvar[s].detach().mean()),
             "train_size": float(n), "holdout_size": float(held[s]), "seconds": seconds} for s in range(s_count)]
