"""The one trainer (primacy/mbpo/trainer.py): S seeds' dynamics ensembles trained at once as S single trainings."""

import copy

import pytest
import torch

from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble
from primacy.mbpo.trainer import make_optimizer, train_ensemble

OBS, ACT, N = 3, 2, 300
CFG = DynamicsConfig(members=3, elites=2, hidden=[16, 16], batch_size=32, patience=2, holdout_ratio=0.2,
                     precision="fp32")  # compared at fp32 tolerances


def _data(seed: int, noise: float, n: int = N) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(100 + seed)
    obs, act = torch.randn(n, OBS, generator=g), torch.randn(n, ACT, generator=g)
    next_obs = 0.9 * obs + 0.3 * act.sum(-1, keepdim=True) + noise * torch.randn(n, OBS, generator=g)
    return {"obs": obs, "act": act, "rew": obs.sum(-1) - act.square().sum(-1), "next_obs": next_obs}


def _stack(singles, optims, seeds):
    model = ProbabilisticEnsemble(OBS, ACT, CFG, seeds=seeds)
    optim = make_optimizer(model, CFG)
    model.load_seed_states([m.seed_state(0) for m in singles])
    optim.load_seed_states([o.seed_state(0) for o in optims])
    return model, optim


def _assert_seed_equals(model, optim, s, single, single_optim):
    mine, theirs = model.seed_state(s), single.seed_state(0)
    assert mine.keys() == theirs.keys()
    for k, v in theirs.items():
        assert mine[k].shape == v.shape, k
        torch.testing.assert_close(mine[k], v, rtol=1e-4, atol=1e-5, msg=k)
    theirs, cut = single_optim.seed_state(0), optim.seed_state(s)
    assert cut["param_groups"] == theirs["param_groups"] and cut["state"].keys() == theirs["state"].keys()
    for i, entry in cut["state"].items():
        assert torch.equal(entry["step"], theirs["state"][i]["step"]), i  # its own step count
        for k in ("exp_avg", "exp_avg_sq"):
            torch.testing.assert_close(entry[k], theirs["state"][i][k], rtol=1e-2, atol=1e-3, msg=f"{i}.{k}")


def test_seed_axis_trains_each_seed_as_its_single_training_would():
    seeds = 3
    data = [_data(s, noise) for s, noise in enumerate((0.05, 0.3, 0.01))]  # they stop at different epochs
    singles = []
    for s in range(seeds):
        torch.manual_seed(s)
        singles.append(ProbabilisticEnsemble(OBS, ACT, CFG))
    optims = [make_optimizer(m, CFG) for m in singles]
    model, optim = _stack(singles, optims, seeds)
    for s in range(seeds):  # the stacked model starts from each single's weights
        _assert_seed_equals(model, optim, s, singles[s], optims[s])
    gens = [torch.Generator().manual_seed(7 + s) for s in range(seeds)]
    mine = train_ensemble(model, optim, data, CFG, [copy.deepcopy(g) for g in gens])
    theirs = [train_ensemble(m, o, [d], CFG, [g])[0] for m, o, d, g in zip(singles, optims, data, gens, strict=True)]
    epochs = [t["epochs"] for t in theirs]
    assert len(set(epochs)) > 1, "the test needs seeds that stop at different epochs"
    assert len(mine) == seeds
    for s in range(seeds):
        assert mine[s]["epochs"] == theirs[s]["epochs"] and mine[s]["updates"] == theirs[s]["updates"]
        for k, v in theirs[s].items():
            if k != "seconds":
                assert mine[s][k] == pytest.approx(v, rel=1e-4, abs=1e-6), (s, k)
        assert torch.equal(model.elites[s], singles[s].elites[0])
        _assert_seed_equals(model, optim, s, singles[s], optims[s])
    # the second training starts from where each seed's first left it
    data2 = [_data(10 + s, 0.1) for s in range(seeds)]
    mine = train_ensemble(model, optim, data2, CFG, [copy.deepcopy(g) for g in gens])
    theirs = [train_ensemble(m, o, [d], CFG, [g])[0] for m, o, d, g in zip(singles, optims, data2, gens, strict=True)]
    for s in range(seeds):
        assert mine[s]["epochs"] == theirs[s]["epochs"]
        assert mine[s]["holdout_mse"] == pytest.approx(theirs[s]["holdout_mse"], rel=1e-3)
        _assert_seed_equals(model, optim, s, singles[s], optims[s])


def test_one_seed_training_is_deterministic(assert_same_state):
    """Two identical one-seed trainings (same initial weights, data and generator) end bit for bit equal:
    weights, bounds, scaler, elites, optimizer state and statistics; a second training, too."""

    def run():
        torch.manual_seed(3)
        model = ProbabilisticEnsemble(OBS, ACT, CFG)
        optim = make_optimizer(model, CFG)
        gen = torch.Generator().manual_seed(11)
        stats = [train_ensemble(model, optim, [_data(s, 0.1)], CFG, [gen])[0] for s in range(2)]
        return model, optim, stats, gen

    a, b = run(), run()
    assert a[2][0]["updates"] > 0
    assert_same_state(a[0].state_dict(), b[0].state_dict())
    assert_same_state(a[1].seed_state(0), b[1].seed_state(0))
    for x, y in zip(a[2], b[2], strict=True):
        assert {k: v for k, v in x.items() if k != "seconds"} == {k: v for k, v in y.items() if k != "seconds"}
    assert torch.equal(a[3].get_state(), b[3].get_state())  # the generators drew the same


def test_the_trainer_refuses_mismatched_work():
    model = ProbabilisticEnsemble(OBS, ACT, CFG, seeds=2)
    assert model.members == 6 and model.elites.shape == (2, 2) and model.max_logvar.shape == (2, 1, 1, 1 + OBS)
    with pytest.raises(ValueError, match="one buffer and one generator per seed"):
        train_ensemble(model, make_optimizer(model, CFG), [_data(0, 0.1)], CFG, [torch.Generator()])
    with pytest.raises(ValueError, match="SeedAdam"):
        train_ensemble(model, torch.optim.Adam(model.parameters()), [_data(0, 0.1)] * 2, CFG, [torch.Generator()] * 2)
    with pytest.raises(ValueError, match="same number of transitions"):
        train_ensemble(model, make_optimizer(model, CFG), [_data(0, 0.1), _data(1, 0.1, n=N - 10)], CFG,
                       [torch.Generator(), torch.Generator()])


def test_a_fixed_budget_takes_exactly_its_steps_and_keeps_the_last_weights():
    """``early_stopping=false``: no patience stop and no best-epoch restore; ``max_updates`` steps exactly."""
    from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble
    from primacy.mbpo.trainer import make_optimizer, train_ensemble

    g = torch.Generator().manual_seed(0)
    n = 300
    data = {"obs": torch.randn(n, 3, generator=g), "act": torch.rand(n, 2, generator=g) * 2 - 1,
            "rew": torch.randn(n, generator=g), "next_obs": torch.randn(n, 3, generator=g)}  # noise: no fit
    weights = []
    for early in (True, False):
        cfg = DynamicsConfig(members=3, elites=2, hidden=[16], batch_size=32, patience=1, improvement=0.99,
                             max_updates=40, early_stopping=early, precision="fp32")
        torch.manual_seed(0)
        model = ProbabilisticEnsemble(3, 2, cfg)
        seen = []

        def snap(epoch, mse, model=model, seen=seen):
            seen.append({k: v.clone() for k, v in model.net.state_dict().items()})

        stats = train_ensemble(model, make_optimizer(model, cfg), [data], cfg, [torch.Generator().manual_seed(1)],
                               on_epoch=snap)[0]
        weights.append((stats, seen, {k: v.clone() for k, v in model.net.state_dict().items()}))
    (stopped, _, _), (fixed, seen, last) = weights
    assert fixed["updates"] == 40 and stopped["updates"] < 40  # a 99% improvement never comes: patience 1 stops it
    assert all(torch.equal(v, seen[-1][k]) for k, v in last.items())  # the last epoch's weights, not a snapshot
    assert fixed["best_epoch_mean"] == fixed["epochs"] - 1
    with pytest.raises(Exception, match="fixed budget"):
        DynamicsConfig(early_stopping=False)
