"""overlay=paper_code: each item changes exactly the behaviour it names (the paper's own MBPO code)."""

import pytest
import torch

from primacy.config import build_config
from primacy.mbpo import dynamics
from primacy.mbpo.dynamics import (
    DynamicsConfig,
    ProbabilisticEnsemble,
    _shuffle_rows,
    _split_and_standardise,
    bootstrap_indices,
    make_optimizer,
    train_ensemble,
    weight_decay_loss,
)

OBS, ACT = 3, 2


def _data(n: int, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    obs, act = torch.randn(n, OBS, generator=g), torch.rand(n, ACT, generator=g) * 2 - 1
    next_obs = obs + 0.1 * torch.cat([act, act[:, :1]], 1) + 0.01 * torch.randn(n, OBS, generator=g)
    return obs, act, -(obs**2).sum(1), next_obs


def _cfg(**kw) -> DynamicsConfig:
    return DynamicsConfig(**{"members": 4, "elites": 2, "hidden": [16, 16], "batch_size": 32, "patience": 2, **kw})


def test_the_overlay_sets_each_item_and_only_humanoid_gets_the_1000_step_cadence():
    default = build_config("mbpo", ["env=Hopper-v5"], check=False).model
    paper = build_config("mbpo", ["env=Hopper-v5", "overlay=paper_code"], check=False)
    m = paper.model
    assert (m.hidden, m.act, m.score_before, m.bootstrap, m.shared_batches) == ([200] * 4, "swish", True, False, True)
    assert (m.holdout_ratio, m.holdout_cap, m.decay_form) == (0.1, 0, "full")
    assert (default.score_before, default.shared_batches, default.decay_form) == (False, False, "half")
    assert paper.model.interval == 250
    humanoid = build_config("mbpo", ["env=Humanoid-v5", "overlay=paper_code"], check=False)
    assert humanoid.model.interval == 1000 and humanoid.rollout.coupled
    assert build_config("mbpo", ["env=Humanoid-v5"], check=False).model.interval == 250


@pytest.mark.parametrize("score_before", [True, False])
def test_a_training_whose_holdout_never_improves_keeps_the_weights_only_when_scored_before(score_before,
                                                                                         monkeypatch):
    cfg = _cfg(score_before=score_before)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    before = {k: v.clone() for k, v in model.net.state_dict().items()}
    real, scores = dynamics._holdout_mse, []

    def scored(m, x, y):  # the first score is real; every later one is 2x it: training never improves
        mse = real(m, x, y)
        if not scores:
            scores.append(mse.clone())
            return mse
        return 2 * scores[0]

    monkeypatch.setattr(dynamics, "_holdout_mse", scored)
    stats = train_ensemble(model, make_optimizer(model, cfg), *_data(400), cfg, torch.Generator().manual_seed(0))
    same = all(torch.equal(v, model.net.state_dict()[k]) for k, v in before.items())
    assert stats["updates"] > 0
    assert same is score_before  # the paper's code keeps the pre-training weights; the default keeps epoch 1's


def test_shared_batches_give_every_member_the_same_minibatches(monkeypatch):
    g = torch.Generator().manual_seed(0)
    idx = bootstrap_indices(50, 4, False, g, shared=True)
    assert (idx == idx[0]).all() and sorted(idx[0].tolist()) == list(range(50))
    assert not (_shuffle_rows(idx, g) == _shuffle_rows(idx, g, shared=True)[0]).all()
    seen = []
    real = dynamics.train_epoch
    monkeypatch.setattr(dynamics, "train_epoch", lambda m, o, x, y, order, *a, **kw: seen.append(order) or
                        real(m, o, x, y, order, *a, **kw))
    for shared in (True, False):
        cfg = _cfg(bootstrap=False, shared_batches=shared, max_epochs=1)
        model = ProbabilisticEnsemble(OBS, ACT, cfg)
        train_ensemble(model, make_optimizer(model, cfg), *_data(300), cfg, torch.Generator().manual_seed(1))
        order = seen[-1]
        assert bool((order == order[0]).all()) is shared
    with pytest.raises(ValueError, match="needs model.bootstrap=false"):
        DynamicsConfig(shared_batches=True)


def test_holdout_ten_percent_without_cap():
    obs, act, rew, next_obs = _data(60_000)
    g = torch.Generator().manual_seed(0)
    for cfg, expected in ((_cfg(), 5000), (_cfg(holdout_ratio=0.1, holdout_cap=0), 6000)):
        model = ProbabilisticEnsemble(OBS, ACT, cfg)
        x_train, _, x_hold, _ = _split_and_standardise(model, obs, act, rew, next_obs, cfg, g)
        assert x_hold.shape[0] == expected and x_train.shape[0] == 60_000 - expected


def test_full_decay_form_drops_the_half():
    half, full = _cfg(weight_decay=[0.5, 1.0, 2.0]), _cfg(weight_decay=[0.5, 1.0, 2.0], decay_form="full")
    model = ProbabilisticEnsemble(OBS, ACT, half)
    assert torch.allclose(weight_decay_loss(model, full.weight_decay, full.decay_form),
                          2 * weight_decay_loss(model, half.weight_decay))
    decays = [sorted(g["weight_decay"] for g in make_optimizer(model, c).param_groups) for c in (half, full)]
    assert decays == [[0.0, 0.5, 1.0, 2.0], [0.0, 1.0, 2.0, 4.0]]  # the gradient of c*sum(w^2) is 2cw
