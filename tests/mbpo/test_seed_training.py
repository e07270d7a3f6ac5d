"""Training S seeds' dynamics ensembles at once (a seed-axis ensemble) as S single trainings would."""

import copy

import pytest
import torch

from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble, make_optimizer, train_ensemble
from primacy.mbpo.seed_training import ensemble_rows, seed_optimizer, train_seed_ensembles
from primacy.nn.seed_slices import cut_module, join_modules

OBS, ACT, N = 3, 2, 300
CFG = DynamicsConfig(members=3, elites=2, hidden=[16, 16], batch_size=32, patience=2, holdout_ratio=0.2,
                     precision="fp32")  # compared at fp32 tolerances


def _data(seed: int, noise: float) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(100 + seed)
    obs, act = torch.randn(N, OBS, generator=g), torch.randn(N, ACT, generator=g)
    next_obs = 0.9 * obs + 0.3 * act.sum(-1, keepdim=True) + noise * torch.randn(N, OBS, generator=g)
    return {"obs": obs, "act": act, "rew": obs.sum(-1) - act.square().sum(-1), "next_obs": next_obs}


def _stack(singles, optims, seeds):
    model = ProbabilisticEnsemble(OBS, ACT, CFG, seeds=seeds)
    optim = seed_optimizer(model, CFG)
    model.load_state_dict(join_modules([m.state_dict() for m in singles], lambda k: ensemble_rows(k, CFG.members)))
    optim.load_seed_states([o.state_dict() for o in optims])
    return model, optim


def _assert_seed_equals(model, optim, s, single, single_optim):
    mine = cut_module(model.state_dict(), lambda k: ensemble_rows(k, CFG.members), s)
    for k, v in single.state_dict().items():
        torch.testing.assert_close(mine[k], v, rtol=1e-4, atol=1e-5, msg=k)
    theirs, cut = single_optim.state_dict(), optim.seed_state(s)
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
    gens = [torch.Generator().manual_seed(7 + s) for s in range(seeds)]
    mine = train_seed_ensembles(model, optim, data, CFG, [copy.deepcopy(g) for g in gens])
    theirs = [train_ensemble(m, o, d["obs"], d["act"], d["rew"], d["next_obs"], CFG, g)
              for m, o, d, g in zip(singles, optims, data, gens, strict=True)]
    epochs = [t["epochs"] for t in theirs]
    assert len(set(epochs)) > 1, "the test needs seeds that stop at different epochs"
    for s in range(seeds):
        assert mine[s]["epochs"] == theirs[s]["epochs"] and mine[s]["updates"] == theirs[s]["updates"]
        for k, v in theirs[s].items():
            if k != "seconds":
                assert mine[s][k] == pytest.approx(v, rel=1e-4, abs=1e-6), (s, k)
        assert torch.equal(model.elites[s], singles[s].elites)
        _assert_seed_equals(model, optim, s, singles[s], optims[s])
    # the second training starts from where each seed's first left it
    data2 = [_data(10 + s, 0.1) for s in range(seeds)]
    mine = train_seed_ensembles(model, optim, data2, CFG, [copy.deepcopy(g) for g in gens])
    theirs = [train_ensemble(m, o, d["obs"], d["act"], d["rew"], d["next_obs"], CFG, g)
              for m, o, d, g in zip(singles, optims, data2, gens, strict=True)]
    for s in range(seeds):
        assert mine[s]["epochs"] == theirs[s]["epochs"]
        assert mine[s]["holdout_mse"] == pytest.approx(theirs[s]["holdout_mse"], rel=1e-3)
        _assert_seed_equals(model, optim, s, singles[s], optims[s])


def test_seed_axis_ensemble_refuses_one_seed_work():
    model = ProbabilisticEnsemble(OBS, ACT, CFG, seeds=2)
    assert model.members == 6 and model.elites.shape == (2, 2) and model.max_logvar.shape == (2, 1 + OBS)
    with pytest.raises(ValueError, match="rolls out per seed"):
        model.step(torch.zeros(4, OBS), torch.zeros(4, ACT))
    with pytest.raises(ValueError, match="one buffer and generator per seed"):
        train_seed_ensembles(model, seed_optimizer(model, CFG), [_data(0, 0.1)], CFG, [torch.Generator()])
    with pytest.raises(ValueError, match="SeedAdam"):
        train_seed_ensembles(model, make_optimizer(model, CFG), [_data(0, 0.1)] * 2, CFG, [torch.Generator()] * 2)
