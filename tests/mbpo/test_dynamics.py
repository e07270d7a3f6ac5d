"""Tests of the MBPO dynamics ensemble (primacy/mbpo/dynamics.py) and its trainer (primacy/mbpo/trainer.py)."""

from __future__ import annotations

import math

import pytest
import torch
import torch.nn.functional as F
from torch import nn

from primacy.mbpo import dynamics
from primacy.mbpo.dynamics import (
    DynamicsConfig,
    ProbabilisticEnsemble,
    gaussian_nll,
    layer_decays,
    weight_decay_loss,
)
from primacy.mbpo.trainer import bootstrap_indices, make_optimizer, train_ensemble

OBS, ACT = 3, 2


def small_cfg(**kw) -> DynamicsConfig:
    base = dict(members=4, elites=2, hidden=[16, 16], act="swish", batch_size=32, patience=3, max_epochs=40,
                precision="fp32")  # the math against fp32 references (bf16: tests/nn/test_precision.py)
    base.update(kw)
    return DynamicsConfig(**base)


def linear_system(n: int, gen: torch.Generator, noise: float = 0.01):
    """s' = s + 0.1·a + noise, r = -|s|²."""
    obs = torch.randn(n, OBS, generator=gen)
    act = torch.rand(n, ACT, generator=gen) * 2 - 1
    delta = 0.1 * torch.cat([act, act[:, :1]], dim=1)
    next_obs = obs + delta + noise * torch.randn(n, OBS, generator=gen)
    rew = -(obs**2).sum(1)
    return obs, act, rew, next_obs


def as_data(obs, act, rew, next_obs) -> dict[str, torch.Tensor]:
    return {"obs": obs, "act": act, "rew": rew, "next_obs": next_obs}


def train(model, opt, system, cfg, generator, on_epoch=None) -> dict[str, float]:
    """One seed's training (``model`` of one seed) on ``system`` (``linear_system``'s tuple): its stats."""
    return train_ensemble(model, opt, [as_data(*system)], cfg, [generator], on_epoch)[0]


@pytest.mark.parametrize("seeds", [1, 2])
def test_forward_equals_per_member_computation(generator, seeds):
    cfg = small_cfg(members=3, hidden=[8, 6], act="swish", init="uniform")
    model = ProbabilisticEnsemble(OBS, ACT, cfg, seeds=seeds)
    assert model.members == 3 * seeds and model.max_logvar.shape == (seeds, 1, 1, 1 + OBS)
    assert model.input_mean.shape == (seeds, OBS + ACT) and model.elites.shape == (seeds, cfg.elites)
    for s in range(seeds):  # each seed its own scaler and bounds
        model.fit_scaler(torch.randn(50, OBS + ACT, generator=generator) * (3 + s) + 1 - s, seed=s)
    with torch.no_grad():
        for s in range(seeds):
            model.max_logvar[s].copy_(torch.linspace(-1, 1, 1 + OBS) + 0.3 * s)
            model.min_logvar[s].copy_(torch.linspace(-5, -3, 1 + OBS) - 0.2 * s)
    layers = [*model.net.hidden, model.net.head]
    means = []
    for s in range(seeds):
        obs, act = torch.randn(3, 10, OBS, generator=generator), torch.randn(3, 10, ACT, generator=generator)
        mean, logvar = model(obs, act, seed=s)
        assert mean.shape == logvar.shape == (3, 10, 1 + OBS)
        hi, lo = model.max_logvar[s, 0, 0], model.min_logvar[s, 0, 0]
        for i in range(3):
            row = s * 3 + i  # seed s's member i
            assert model.rows(s)[i] == row
            mods: list[nn.Module] = []
            for j, layer in enumerate(layers):
                lin = nn.Linear(layer.in_features, layer.out_features)
                lin.weight.data.copy_(layer.weight[row].T)
                lin.bias.data.copy_(layer.bias[row, 0])
                mods += [lin] if j == len(layers) - 1 else [lin, nn.SiLU()]
            x = (torch.cat([obs[i], act[i]], -1) - model.input_mean[s]) / model.input_std[s]
            out = nn.Sequential(*mods)(x)
            lv = hi - F.softplus(hi - out[:, 1 + OBS :])
            lv = lo + F.softplus(lv - lo)
            torch.testing.assert_close(mean[i], out[:, : 1 + OBS])
            torch.testing.assert_close(logvar[i], lv)
        # A 2-D input is broadcast to every member; `members` selects (and orders) members.
        mean2, _ = model(obs[1], act[1], seed=s)
        torch.testing.assert_close(mean2[1], mean[1])
        sel, _ = model(obs[[2, 0]], act[[2, 0]], seed=s, members=torch.tensor([2, 0]))
        torch.testing.assert_close(sel, mean[[2, 0]])
        means.append((model.standardise(obs, act, s), mean, logvar))
    # Without a seed, predict takes every member's inputs [S·M, B, in] and clamps with each seed's bounds.
    mean_all, logvar_all = model.predict(torch.cat([x for x, _, _ in means]))
    torch.testing.assert_close(mean_all, torch.cat([m for _, m, _ in means]))
    torch.testing.assert_close(logvar_all, torch.cat([lv for _, _, lv in means]))


def test_scaler_and_reset_layers():
    model = ProbabilisticEnsemble(OBS, ACT, small_cfg(), seeds=2)
    inputs = torch.randn(100, OBS + ACT)
    inputs[:, 1] = 4.0  # a constant column: std floored to 1
    model.fit_scaler(inputs, seed=1)
    assert model.input_std[1, 1] == 1.0 and model.input_mean[1, 1] == 4.0
    torch.testing.assert_close(model.input_std[1, 0], inputs[:, 0].std(correction=0))
    torch.testing.assert_close(model.input_mean[1], inputs.mean(0))
    assert torch.equal(model.input_mean[0], torch.zeros(OBS + ACT))  # the other seed's scaler is untouched
    assert torch.equal(model.input_std[0], torch.ones(OBS + ACT))
    assert [name for name, _ in model.reset_layers()] == ["net.hidden.0", "net.hidden.1"]  # qualified paths
    assert model.reset_layers()[1][1] is model.net.hidden[1]


def _distinguishable(generator: torch.Generator, seeds: int = 1) -> ProbabilisticEnsemble:
    """Row r of the net (seed r // 5's member r % 5) predicts reward ≈ 1000·r + O(1) with negligible
    variance; the last seed's elites are members [4, 1, 2], any other seed's [0, 3, 4]."""
    model = ProbabilisticEnsemble(OBS, ACT, small_cfg(members=5, elites=3), seeds=seeds)
    with torch.no_grad():
        model.net.head.bias[:, 0, 0] += 1000 * torch.arange(5.0 * seeds)
        model.max_logvar.fill_(-30.0)
        model.min_logvar.fill_(-40.0)
        model.elites.copy_(torch.tensor([0, 3, 4]))
        model.elites[-1].copy_(torch.tensor([4, 1, 2]))
    return model


@pytest.mark.parametrize("seeds", [1, 2])
@pytest.mark.parametrize("n", [1, 2, 99, 103])  # 1, 2: fewer states than padding slots (late in a rollout)
def test_step_routes_each_state_through_one_elite(generator, n, seeds):
    model = _distinguishable(generator, seeds)
    seed = seeds - 1  # with two seeds: the second seed's ensemble, rows 5..9
    obs, act = torch.randn(n, OBS, generator=generator), torch.randn(n, ACT, generator=generator)
    next_obs, rew = model.step(obs, act, torch.Generator().manual_seed(1), seed=seed)
    assert next_obs.shape == (n, OBS) and rew.shape == (n,)
    row = (rew / 1000).round().long()
    assert ((row >= 5 * seed) & (row < 5 * seed + 5)).all()  # only the seed's own members serve
    member = row - 5 * seed
    counts = torch.bincount(member, minlength=5)
    assert counts[[0, 3]].sum() == 0  # non-elites never serve
    assert counts[[4, 1, 2]].min() >= n // 3 and counts.max() <= -(-n // 3)  # balanced shares
    # Each state's output is its serving member's prediction for *that* state.
    mean, _ = model(obs.unsqueeze(0).expand(5, n, OBS), act.unsqueeze(0).expand(5, n, ACT), seed=seed)
    expected = mean[member, torch.arange(n)]
    torch.testing.assert_close(rew, expected[:, 0], atol=1e-3, rtol=0)
    torch.testing.assert_close(next_obs - obs, expected[:, 1:], atol=1e-4, rtol=0)


def test_step_in_chunks_routes_the_same(generator, monkeypatch):
    model = _distinguishable(generator)
    obs, act = torch.randn(101, OBS, generator=generator), torch.randn(101, ACT, generator=generator)
    whole = model.step(obs, act, torch.Generator().manual_seed(3))
    monkeypatch.setattr(dynamics, "STEP_CHUNK", 4)  # 34 states per elite: 9 chunks
    chunked = model.step(obs, act, torch.Generator().manual_seed(3))
    torch.testing.assert_close(chunked, whole)
    member = (chunked[1] / 1000).round().long()
    mean, _ = model(obs.unsqueeze(0).expand(5, -1, -1), act.unsqueeze(0).expand(5, -1, -1), seed=0)
    torch.testing.assert_close(chunked[0] - obs, mean[member, torch.arange(101), 1:], atol=1e-4, rtol=0)


def test_step_reproducible_and_stochastic(generator):
    model = ProbabilisticEnsemble(OBS, ACT, small_cfg(members=5, elites=3))
    obs, act = torch.randn(64, OBS, generator=generator), torch.randn(64, ACT, generator=generator)
    a = model.step(obs, act, torch.Generator().manual_seed(7))
    b = model.step(obs, act, torch.Generator().manual_seed(7))
    c = model.step(obs, act, torch.Generator().manual_seed(8))
    torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert not torch.equal(a[0], c[0])
    assert not a[0].requires_grad


def test_bootstrap_indices_differ_between_members(generator):
    idx = bootstrap_indices(200, 5, True, generator)
    assert idx.shape == (5, 200) and idx.min() >= 0 and idx.max() < 200
    assert all(not torch.equal(idx[i], idx[j]) for i in range(5) for j in range(i))
    assert all(idx[i].unique().numel() < 200 for i in range(5))  # with replacement
    perms = bootstrap_indices(200, 5, False, generator)
    assert all(torch.equal(p.sort().values, torch.arange(200)) for p in perms)
    assert all(not torch.equal(perms[i], perms[j]) for i in range(5) for j in range(i))


def test_members_get_their_own_minibatches(generator):
    """Identical members trained one epoch diverge: each gets its own minibatch order."""
    cfg = small_cfg(bootstrap=False, max_epochs=1)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    with torch.no_grad():
        for p in model.net.parameters():
            p.copy_(p[:1].expand_as(p))
    train(model, make_optimizer(model, cfg), linear_system(300, generator), cfg, generator)
    w = model.net.hidden[0].weight
    assert all(not torch.allclose(w[0], w[i]) for i in range(1, cfg.members))


def test_early_stopping_restores_each_members_best_weights(generator):
    cfg = small_cfg(lr=0.03, patience=3, max_epochs=400, batch_size=16, improvement=0.01)  # patience stops it
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    history: list[tuple[torch.Tensor, dict[str, torch.Tensor]]] = []

    def hook(epoch: int, mse: torch.Tensor) -> None:
        assert epoch == len(history)
        history.append((mse.clone(), {k: p.detach().clone() for k, p in model.net.named_parameters()}))

    stats = train(model, make_optimizer(model, cfg), linear_system(200, generator), cfg, generator, hook)
    assert stats["epochs"] == len(history) < cfg.max_epochs  # stopped by patience
    best = torch.full((cfg.members,), math.inf)
    best_epoch = torch.zeros(cfg.members, dtype=torch.long)
    last_improved = 0
    for epoch, (mse, _) in enumerate(history):
        improved = mse < best * (1 - cfg.improvement)
        best, best_epoch = torch.where(improved, mse, best), torch.where(improved, epoch, best_epoch)
        last_improved = epoch if improved.any() else last_improved
    assert len(history) == last_improved + cfg.patience + 1
    assert best_epoch.unique().numel() > 1  # members have different best epochs
    final = dict(model.net.named_parameters())
    for i, e in enumerate(best_epoch.tolist()):
        for k, p in final.items():
            torch.testing.assert_close(p[i], history[e][1][k][i], rtol=0, atol=0)
    last = history[-1][1]["hidden.0.weight"]
    assert all(not torch.equal(final["hidden.0.weight"][i], last[i]) for i in range(cfg.members))
    # Elites: the members with the lowest holdout MSE of their restored (best) weights.
    assert set(model.elites[0].tolist()) == set(best.argsort()[: cfg.elites].tolist())
    assert model.elites[0].tolist() == best.argsort()[: cfg.elites].tolist()
    assert stats["holdout_mse"] == pytest.approx(float(best[model.elites[0]].mean()), rel=1e-5)
    assert stats["holdout_mse_all"] == pytest.approx(float(best.mean()), rel=1e-5)


def test_caps_on_epochs_and_updates(generator):
    data = linear_system(200, generator)
    cfg = small_cfg(max_updates=7, max_epochs=0, batch_size=32)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    stats = train(model, make_optimizer(model, cfg), data, cfg, generator)
    assert stats["updates"] == 7 and stats["epochs"] == 2  # 5 batches per epoch of 160
    cfg = small_cfg(max_epochs=2, patience=100)
    stats = train(model, make_optimizer(model, cfg), data, cfg, generator)
    assert stats["epochs"] == 2 and stats["updates"] == 10
    assert stats["holdout_size"] == 40 and stats["train_size"] == 160


def test_fits_a_known_linear_system(generator):
    cfg = small_cfg(members=3, elites=2, hidden=[64, 64], lr=5e-3, batch_size=64, patience=5, max_epochs=60)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    obs, act, rew, next_obs = linear_system(1000, generator)
    stats = train(model, make_optimizer(model, cfg), (obs, act, rew, next_obs), cfg, generator)
    target_var = torch.cat([rew[:, None], next_obs - obs], 1).var(0).mean()
    assert stats["holdout_mse"] < 0.02 * float(target_var)
    obs, act, rew, next_obs = linear_system(500, generator, noise=0.0)
    mean, logvar = model(obs, act, seed=0, members=model.elites[0])
    assert (mean[..., 1:] - (next_obs - obs)).abs().mean() < 0.01  # |Δ| itself is ~0.05
    assert (mean[..., 0] - rew).abs().mean() < 0.1 * rew.abs().mean()
    assert logvar[..., 1:].mean() < math.log(0.01)  # the noise variance is 1e-4


@pytest.mark.parametrize("seeds", [1, 2])
def test_weight_decay_is_per_layer(seeds):
    assert layer_decays([1.0, 2.0], 4) == [1.0, 2.0, 2.0, 2.0]
    assert layer_decays([], 2) == [0.0, 0.0]
    cfg = small_cfg(members=2, hidden=[4, 5, 6], weight_decay=[1.0, 2.0, 3.0])
    model = ProbabilisticEnsemble(OBS, ACT, cfg, seeds=seeds)
    layers = [*model.net.hidden, model.net.head]
    with torch.no_grad():
        for v, layer in enumerate(layers, start=1):
            for s in range(seeds):  # seed s's members: weights v·(s + 1)
                layer.weight[model.rows(s)] = float(v * (s + 1))
            layer.bias.fill_(100.0)  # biases are not decayed
    coefs = [1.0, 2.0, 3.0, 3.0]
    loss = weight_decay_loss(model, cfg.weight_decay)
    assert loss.shape == (seeds,)  # each seed's own term, of its members only
    for s in range(seeds):
        expected = sum(0.5 * c * (v * (s + 1)) ** 2 * lay.weight[model.rows(s)].numel()
                       for c, v, lay in zip(coefs, [1, 2, 3, 4], layers, strict=True))
        assert loss[s].item() == pytest.approx(expected)
    loss.sum().backward()
    for c, v, layer in zip(coefs, [1, 2, 3, 4], layers, strict=True):
        for s in range(seeds):
            grad = layer.weight.grad[model.rows(s)]
            torch.testing.assert_close(grad, torch.full_like(grad, c * v * (s + 1)))
        assert layer.bias.grad is None


@pytest.mark.parametrize("seeds", [1, 2])
def test_training_loss_contains_decay_and_bounds(generator, seeds):
    """With lr=0 nothing moves, so train_loss − train_nll is exactly the two extra terms, each seed its own."""
    cfg = small_cfg(max_updates=1, weight_decay=[0.5, 1.0, 2.0], logvar_bound_coef=0.25)
    model = ProbabilisticEnsemble(OBS, ACT, cfg, seeds=seeds)
    with torch.no_grad():
        model.max_logvar[-1].add_(0.7)  # the seeds' bound terms differ
    opt = make_optimizer(model, cfg)
    for group in opt.param_groups:  # a config refuses lr=0; the optimizer is set to it by hand
        group["lr"] = 0.0
    data = [as_data(*linear_system(100, generator)) for _ in range(seeds)]
    stats = train_ensemble(model, opt, data, cfg, [torch.Generator().manual_seed(s) for s in range(seeds)])
    with torch.no_grad():
        bounds = model.max_logvar.sum((1, 2, 3)) - model.min_logvar.sum((1, 2, 3))
        extra = weight_decay_loss(model, cfg.weight_decay) + 0.25 * bounds
    for s in range(seeds):
        assert stats[s]["updates"] == 1
        assert stats[s]["train_loss"] - stats[s]["train_nll"] == pytest.approx(extra[s].item(), rel=1e-4)


def test_optimizer_applies_the_per_layer_decay_gradient(generator):
    """make_optimizer's step on the NLL equals plain Adam on NLL + weight_decay_loss."""
    cfg = small_cfg(members=2, hidden=[8, 8], weight_decay=[0.1, 0.2, 0.3], lr=0.01)
    fused = ProbabilisticEnsemble(OBS, ACT, cfg)
    plain = ProbabilisticEnsemble(OBS, ACT, cfg)
    plain.load_state_dict(fused.state_dict())
    groups = {id(p): g["weight_decay"] for g in make_optimizer(fused, cfg).param_groups for p in g["params"]}
    layers = [*fused.net.hidden, fused.net.head]
    assert [groups[id(layer.weight)] for layer in layers] == [0.1, 0.2, 0.3]
    assert all(groups[id(layer.bias)] == 0.0 for layer in layers) and groups[id(fused.max_logvar)] == 0.0
    opt_f, opt_p = make_optimizer(fused, cfg), torch.optim.Adam(plain.parameters(), lr=cfg.lr)
    x, y = torch.randn(2, 16, OBS + ACT, generator=generator), torch.randn(2, 16, 1 + OBS, generator=generator)
    for _ in range(3):
        for model, opt, decay in ((fused, opt_f, False), (plain, opt_p, True)):
            loss = gaussian_nll(*model.predict(x), y)
            loss = loss + weight_decay_loss(model, cfg.weight_decay).sum() if decay else loss
            opt.zero_grad()
            loss.backward()
            opt.step()
    for (name, a), b in zip(fused.named_parameters(), plain.parameters(), strict=True):
        torch.testing.assert_close(a, b, msg=name)


def test_train_refuses_an_optimizer_without_the_decay(generator):
    cfg = small_cfg(max_epochs=1)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    with pytest.raises(ValueError, match="make_optimizer"):
        train(model, torch.optim.Adam(model.parameters()), linear_system(50, generator), cfg, generator)
    other = make_optimizer(model, small_cfg(max_epochs=1, weight_decay=[0.0]))  # a SeedAdam of other decays
    with pytest.raises(ValueError, match="make_optimizer"):
        train(model, other, linear_system(50, generator), cfg, generator)
