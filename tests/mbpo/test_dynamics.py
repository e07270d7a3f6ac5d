"""Tests of the MBPO dynamics ensemble and its trainer (primacy/mbpo/dynamics.py)."""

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
    bootstrap_indices,
    gaussian_nll,
    layer_decays,
    make_optimizer,
    train_ensemble,
    weight_decay_loss,
)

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


def test_forward_equals_per_member_computation(generator):
    cfg = small_cfg(members=3, hidden=[8, 6], act="swish", init="uniform")
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    model.fit_scaler(torch.randn(50, OBS + ACT, generator=generator) * 3 + 1)
    with torch.no_grad():
        model.max_logvar.copy_(torch.linspace(-1, 1, 1 + OBS))
        model.min_logvar.copy_(torch.linspace(-5, -3, 1 + OBS))
    obs, act = torch.randn(3, 10, OBS, generator=generator), torch.randn(3, 10, ACT, generator=generator)
    mean, logvar = model(obs, act)
    assert mean.shape == logvar.shape == (3, 10, 1 + OBS)
    layers = [*model.net.hidden, model.net.head]
    for i in range(3):
        mods: list[nn.Module] = []
        for j, layer in enumerate(layers):
            lin = nn.Linear(layer.in_features, layer.out_features)
            lin.weight.data.copy_(layer.weight[i].T)
            lin.bias.data.copy_(layer.bias[i, 0])
            mods += [lin] if j == len(layers) - 1 else [lin, nn.SiLU()]
        x = (torch.cat([obs[i], act[i]], -1) - model.input_mean) / model.input_std
        out = nn.Sequential(*mods)(x)
        lv = model.max_logvar - F.softplus(model.max_logvar - out[:, 1 + OBS :])
        lv = model.min_logvar + F.softplus(lv - model.min_logvar)
        torch.testing.assert_close(mean[i], out[:, : 1 + OBS])
        torch.testing.assert_close(logvar[i], lv)
    # A 2-D input is broadcast to every member; `members` selects (and orders) members.
    mean2, _ = model(obs[1], act[1])
    torch.testing.assert_close(mean2[1], mean[1])
    sel, _ = model(obs[[2, 0]], act[[2, 0]], members=torch.tensor([2, 0]))
    torch.testing.assert_close(sel, mean[[2, 0]])


def test_scaler_and_reset_layers():
    model = ProbabilisticEnsemble(OBS, ACT, small_cfg())
    inputs = torch.randn(100, OBS + ACT)
    inputs[:, 1] = 4.0  # a constant column: std floored to 1
    model.fit_scaler(inputs)
    assert model.input_std[1] == 1.0 and model.input_mean[1] == 4.0
    torch.testing.assert_close(model.input_std[0], inputs[:, 0].std(correction=0))
    assert [name for name, _ in model.reset_layers()] == ["net.hidden.0", "net.hidden.1"]  # qualified paths
    assert model.reset_layers()[1][1] is model.net.hidden[1]


def _distinguishable(generator: torch.Generator) -> ProbabilisticEnsemble:
    """Member j predicts reward ≈ 1000·j + O(1) with negligible variance."""
    model = ProbabilisticEnsemble(OBS, ACT, small_cfg(members=5, elites=3))
    with torch.no_grad():
        model.net.head.bias[:, 0, 0] += 1000 * torch.arange(5.0)
        model.max_logvar.fill_(-30.0)
        model.min_logvar.fill_(-40.0)
        model.elites.copy_(torch.tensor([4, 1, 2]))
    return model


@pytest.mark.parametrize("n", [1, 2, 99, 103])  # 1, 2: fewer states than padding slots (late in a rollout)
def test_step_routes_each_state_through_one_elite(generator, n):
    model = _distinguishable(generator)
    obs, act = torch.randn(n, OBS, generator=generator), torch.randn(n, ACT, generator=generator)
    next_obs, rew = model.step(obs, act, torch.Generator().manual_seed(1))
    assert next_obs.shape == (n, OBS) and rew.shape == (n,)
    member = (rew / 1000).round().long()
    counts = torch.bincount(member, minlength=5)
    assert counts[[0, 3]].sum() == 0  # non-elites never serve
    assert counts[[4, 1, 2]].min() >= n // 3 and counts.max() <= -(-n // 3)  # balanced shares
    # Each state's output is its serving member's prediction for *that* state.
    mean, _ = model(obs.unsqueeze(0).expand(5, n, OBS), act.unsqueeze(0).expand(5, n, ACT))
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
    mean, _ = model(obs.unsqueeze(0).expand(5, -1, -1), act.unsqueeze(0).expand(5, -1, -1))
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
    train_ensemble(model, make_optimizer(model, cfg), *linear_system(300, generator), cfg, generator)
    w = model.net.hidden[0].weight
    assert all(not torch.allclose(w[0], w[i]) for i in range(1, cfg.members))


def test_early_stopping_restores_each_members_best_weights(generator):
    cfg = small_cfg(lr=0.03, patience=3, max_epochs=400, batch_size=16, improvement=0.01)  # patience stops it
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    history: list[tuple[torch.Tensor, dict[str, torch.Tensor]]] = []

    def hook(epoch: int, mse: torch.Tensor) -> None:
        assert epoch == len(history)
        history.append((mse.clone(), {k: p.detach().clone() for k, p in model.net.named_parameters()}))

    stats = train_ensemble(model, make_optimizer(model, cfg), *linear_system(200, generator), cfg, generator, hook)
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
    assert set(model.elites.tolist()) == set(best.argsort()[: cfg.elites].tolist())
    assert model.elites.tolist() == best.argsort()[: cfg.elites].tolist()
    assert stats["holdout_mse"] == pytest.approx(float(best[model.elites].mean()), rel=1e-5)
    assert stats["holdout_mse_all"] == pytest.approx(float(best.mean()), rel=1e-5)


def test_caps_on_epochs_and_updates(generator):
    data = linear_system(200, generator)
    cfg = small_cfg(max_updates=7, max_epochs=0, batch_size=32)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    stats = train_ensemble(model, make_optimizer(model, cfg), *data, cfg, generator)
    assert stats["updates"] == 7 and stats["epochs"] == 2  # 5 batches per epoch of 160
    cfg = small_cfg(max_epochs=2, patience=100)
    stats = train_ensemble(model, make_optimizer(model, cfg), *data, cfg, generator)
    assert stats["epochs"] == 2 and stats["updates"] == 10
    assert stats["holdout_size"] == 40 and stats["train_size"] == 160


def test_fits_a_known_linear_system(generator):
    cfg = small_cfg(members=3, elites=2, hidden=[64, 64], lr=5e-3, batch_size=64, patience=5, max_epochs=60)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    obs, act, rew, next_obs = linear_system(1000, generator)
    stats = train_ensemble(model, make_optimizer(model, cfg), obs, act, rew, next_obs, cfg, generator)
    target_var = torch.cat([rew[:, None], next_obs - obs], 1).var(0).mean()
    assert stats["holdout_mse"] < 0.02 * float(target_var)
    obs, act, rew, next_obs = linear_system(500, generator, noise=0.0)
    mean, logvar = model(obs, act, members=model.elites)
    assert (mean[..., 1:] - (next_obs - obs)).abs().mean() < 0.01  # |Δ| itself is ~0.05
    assert (mean[..., 0] - rew).abs().mean() < 0.1 * rew.abs().mean()
    assert logvar[..., 1:].mean() < math.log(0.01)  # the noise variance is 1e-4


def test_weight_decay_is_per_layer():
    assert layer_decays([1.0, 2.0], 4) == [1.0, 2.0, 2.0, 2.0]
    assert layer_decays([], 2) == [0.0, 0.0]
    cfg = small_cfg(members=2, hidden=[4, 5, 6], weight_decay=[1.0, 2.0, 3.0])
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    layers = [*model.net.hidden, model.net.head]
    with torch.no_grad():
        for v, layer in enumerate(layers, start=1):
            layer.weight.fill_(float(v))
            layer.bias.fill_(100.0)  # biases are not decayed
    coefs = [1.0, 2.0, 3.0, 3.0]
    expected = sum(0.5 * c * v**2 * lay.weight.numel() for c, v, lay in zip(coefs, [1, 2, 3, 4], layers, strict=True))
    loss = weight_decay_loss(model, cfg.weight_decay)
    assert loss.item() == pytest.approx(expected)
    loss.backward()
    for c, v, layer in zip(coefs, [1, 2, 3, 4], layers, strict=True):
        torch.testing.assert_close(layer.weight.grad, torch.full_like(layer.weight, c * v))
        assert layer.bias.grad is None


def test_training_loss_contains_decay_and_bounds(generator):
    """With lr=0 nothing moves, so train_loss − train_nll is exactly the two extra terms."""
    cfg = small_cfg(max_updates=1, weight_decay=[0.5, 1.0, 2.0], logvar_bound_coef=0.25)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    opt = make_optimizer(model, cfg)
    for group in opt.param_groups:  # a config refuses lr=0; the optimizer is set to it by hand
        group["lr"] = 0.0
    stats = train_ensemble(model, opt, *linear_system(100, generator), cfg, generator)
    with torch.no_grad():
        extra = weight_decay_loss(model, cfg.weight_decay) + 0.25 * (model.max_logvar.sum() - model.min_logvar.sum())
    assert stats["updates"] == 1
    assert stats["train_loss"] - stats["train_nll"] == pytest.approx(extra.item(), rel=1e-4)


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
            loss = loss + weight_decay_loss(model, cfg.weight_decay) if decay else loss
            opt.zero_grad()
            loss.backward()
            opt.step()
    for (name, a), b in zip(fused.named_parameters(), plain.parameters(), strict=True):
        torch.testing.assert_close(a, b, msg=name)


def test_train_refuses_an_optimizer_without_the_decay(generator):
    cfg = small_cfg(max_epochs=1)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    with pytest.raises(ValueError, match="make_optimizer"):
        train_ensemble(model, torch.optim.Adam(model.parameters()), *linear_system(50, generator), cfg, generator)
