"""overlay=paper_code: each item changes exactly the behaviour it names (the paper's own MBPO code)."""

import pytest
import torch

from primacy.config import build_config
from primacy.mbpo import trainer
from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble, weight_decay_loss
from primacy.mbpo.trainer import bootstrap_indices, make_optimizer, shuffle_rows, train_ensemble

OBS, ACT = 3, 2


def _data(n: int, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    obs, act = torch.randn(n, OBS, generator=g), torch.rand(n, ACT, generator=g) * 2 - 1
    next_obs = obs + 0.1 * torch.cat([act, act[:, :1]], 1) + 0.01 * torch.randn(n, OBS, generator=g)
    return {"obs": obs, "act": act, "rew": -(obs**2).sum(1), "next_obs": next_obs}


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
    real, scores = model.predict, []

    def scored(x, seed=None, members=None):  # the holdout scores (no grad): the first is real, every later one
        mean, logvar = real(x, seed, members)  # far worse, so training never improves
        if torch.is_grad_enabled():  # a training step
            return mean, logvar
        scores.append(len(scores))
        return (mean, logvar) if len(scores) == 1 else (mean + 1e3, logvar)

    monkeypatch.setattr(model, "predict", scored)
    stats = train_ensemble(model, make_optimizer(model, cfg), [_data(400)], cfg, [torch.Generator().manual_seed(0)])[0]
    same = all(torch.equal(v, model.net.state_dict()[k]) for k, v in before.items())
    assert stats["updates"] > 0 and len(scores) > 2
    assert same is score_before  # the paper's code keeps the pre-training weights; the default keeps epoch 1's


def test_shared_batches_give_every_member_the_same_minibatches(monkeypatch):
    g = torch.Generator().manual_seed(0)
    idx = bootstrap_indices(50, 4, False, g, shared=True)
    assert (idx == idx[0]).all() and sorted(idx[0].tolist()) == list(range(50))
    assert not (shuffle_rows(idx, g) == shuffle_rows(idx, g, shared=True)[0]).all()
    seen = []
    real = trainer.train_epoch
    monkeypatch.setattr(trainer, "train_epoch", lambda m, o, x, y, order, *a, **kw: seen.append(order) or
                        real(m, o, x, y, order, *a, **kw))
    for seeds in (1, 2):
        for shared in (True, False):
            cfg = _cfg(bootstrap=False, shared_batches=shared, max_epochs=1)
            model = ProbabilisticEnsemble(OBS, ACT, cfg, seeds=seeds)
            gens = [torch.Generator().manual_seed(1 + s) for s in range(seeds)]
            train_ensemble(model, make_optimizer(model, cfg), [_data(300, s) for s in range(seeds)], cfg, gens)
            order = seen[-1].view(seeds, cfg.members, -1)  # each seed's members' orders
            assert bool((order == order[:, :1]).all()) is shared  # shared within a seed's members
            if seeds == 2:  # but the seeds draw their own orders (into their own rows)
                n = order.shape[-1]
                assert not torch.equal(order[0], order[1] - n)
    with pytest.raises(ValueError, match="needs model.bootstrap=false"):
        DynamicsConfig(shared_batches=True)


def test_holdout_ten_percent_without_cap():
    data = _data(60_000)
    for cfg, expected in ((_cfg(max_updates=1), 5000), (_cfg(holdout_ratio=0.1, holdout_cap=0, max_updates=1), 6000)):
        model = ProbabilisticEnsemble(OBS, ACT, cfg)
        stats = train_ensemble(model, make_optimizer(model, cfg), [data], cfg, [torch.Generator().manual_seed(0)])[0]
        assert stats["holdout_size"] == expected and stats["train_size"] == 60_000 - expected
        assert stats["updates"] == 1
        _, _, x_hold, _, held = trainer._seed_data(model, [data], cfg, [torch.Generator().manual_seed(0)])
        assert held == [expected] and x_hold.shape[:2] == (cfg.members, expected)  # the holdout, once per member


def test_full_decay_form_drops_the_half():
    half, full = _cfg(weight_decay=[0.5, 1.0, 2.0]), _cfg(weight_decay=[0.5, 1.0, 2.0], decay_form="full")
    model = ProbabilisticEnsemble(OBS, ACT, half)
    assert torch.allclose(weight_decay_loss(model, full.weight_decay, full.decay_form),
                          2 * weight_decay_loss(model, half.weight_decay))
    decays = [sorted(g["weight_decay"] for g in make_optimizer(model, c).param_groups) for c in (half, full)]
    assert decays == [[0.0, 0.5, 1.0, 2.0], [0.0, 1.0, 2.0, 4.0]]  # the gradient of c*sum(w^2) is 2cw


def test_the_overlay_sets_the_authors_reset_and_utd_items_for_the_target_chosen():
    """The model-UTD rule, and per reset target the authors' reset (REFERENCE.md §2c); a target the overlay
    does not name keeps the defaults, so the overlay composes with every ``reset.target``."""
    none = build_config("mbpo", ["env=Hopper-v5", "overlay=paper_code", "model.utd_mult=10"], check=False)
    assert none.model.utd_rule == "repeat" and none.model.interval == 250 and none.model.trainings_per_event == 10
    model = build_config("mbpo", ["env=Hopper-v5", "overlay=paper_code", "reset.target=model"], check=False).reset
    assert (model.layers, model.init, model.optimizer, model.agent_parts) == ("last:1+head", "torch_default", "keep",
                                                                               "all")
    agent = build_config("mbpo", ["env=Hopper-v5", "overlay=paper_code", "reset.target=agent"], check=False).reset
    assert (agent.layers, agent.init, agent.agent_parts) == ("last:2", "own", "networks")
    sac = build_config("sac", ["env=Hopper-v5", "overlay=paper_code", "reset.target=agent"], check=False).reset
    assert sac.agent_parts == "networks"
    default = build_config("mbpo", ["env=Hopper-v5", "model.utd_mult=10"], check=False).model
    assert default.utd_rule == "interval" and default.interval == 25 and default.trainings_per_event == 1


def test_back_to_back_trainings_train_as_many_times_as_asked_each_on_a_fresh_holdout(monkeypatch):
    """``model.utd_rule=repeat``: one event of a run at utd_mult 3 trains the ensemble 3 times in a row, each
    with a new holdout split; the event's metrics count all three trainings and their gradient steps."""
    from primacy.mbpo import model_learner
    from primacy.run.shell import RunShell

    splits, calls = [], []
    real_split, real_train = trainer.holdout_split, model_learner.train_ensemble

    def split(n, cfg, generator, device):
        hold, train = real_split(n, cfg, generator, device)
        splits.append(hold.clone())
        return hold, train

    def train(*a, **kw):
        out = real_train(*a, **kw)
        calls.append(out[0]["updates"])
        return out

    monkeypatch.setattr(trainer, "holdout_split", split)
    monkeypatch.setattr(model_learner, "train_ensemble", train)

    class Shell:  # what ModelLearner needs of a run shell
        device = torch.device("cpu")

        def declare(self, **parts): ...

        def watch(self, name, params): ...

    cfg = _cfg(utd_mult=3.0, utd_rule="repeat", max_epochs=2)
    shell: RunShell = Shell()  # type: ignore[assignment]
    learner = model_learner.ModelLearner(OBS, ACT, cfg, [shell], [torch.Generator().manual_seed(0)])
    [stats] = learner.train([_data(300)])
    assert len(calls) == 3 and stats["model_trainings"] == 3 and stats["model_updates"] == sum(calls)
    assert len(splits) == 3 and not torch.equal(splits[0], splits[1]) and not torch.equal(splits[1], splits[2])
    with pytest.raises(Exception, match="whole number"):
        _cfg(utd_mult=2.5, utd_rule="repeat")
