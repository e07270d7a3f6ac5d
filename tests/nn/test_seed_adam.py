"""SeedAdam: each seed of a seed-axis network stepped as a one-seed Adam would step it, or not at all."""

import pytest
import torch

from primacy.nn.ensemble import EnsembleLinear
from primacy.nn.seed_adam import SeedAdam


def _adam(params, wd=1e-3):
    return torch.optim.Adam([{"params": params, "weight_decay": wd}], lr=1e-2, fused=True)


def test_active_seeds_step_as_their_own_adam_and_inactive_ones_do_not_move():
    torch.manual_seed(0)
    stacked = EnsembleLinear(4, 3, 2)  # 2 seeds of 2 members
    single = EnsembleLinear(2, 3, 2)
    with torch.no_grad():
        single.weight.copy_(stacked.weight[:2])
        single.bias.copy_(stacked.bias[:2])
    opt = SeedAdam(_adam(list(stacked.parameters())), rows=[2, 2], seeds=2)
    ref = _adam(list(single.parameters()))
    x = torch.randn(4, 5, 3)
    for step in range(4):
        opt.active = [True, step % 2 == 0]  # seed 1 trains at steps 0 and 2 only
        before = stacked.weight[2:].detach().clone()
        opt.zero_grad()
        stacked(x).square().sum().backward()
        opt.step()
        ref.zero_grad()
        single(x[:2]).square().sum().backward()
        ref.step()
        torch.testing.assert_close(stacked.weight[:2], single.weight, rtol=1e-6, atol=1e-7)
        if not opt.active[1]:
            assert torch.equal(stacked.weight[2:], before)  # not one bit moved
    assert [float(opt.state[stacked.weight][f"step.{s}"]) for s in (0, 1)] == [4.0, 2.0]
    mine, theirs = opt.seed_state(0), ref.state_dict()
    assert mine["param_groups"] == theirs["param_groups"]  # loads into the one-seed Adam as is
    assert torch.equal(mine["state"][0]["step"], theirs["state"][0]["step"])
    again = SeedAdam(_adam(list(stacked.parameters())), rows=[2, 2], seeds=2)
    again.load_seed_states([opt.seed_state(0), opt.seed_state(1)])
    for p, q in zip(opt.params, again.params, strict=True):
        assert set(again.state[q]) == set(opt.state[p]) == {"exp_avg", "exp_avg_sq", "step.0", "step.1"}
        for k, v in opt.state[p].items():
            assert torch.equal(again.state[q][k], v)


def _trained(steps: int = 3):
    torch.manual_seed(0)
    stacked = EnsembleLinear(4, 3, 2)  # 2 seeds of 2 members
    opt = SeedAdam(_adam(list(stacked.parameters())), rows=[2, 2], seeds=2)
    x = torch.randn(4, 5, 3)
    for _ in range(steps):
        opt.zero_grad()
        stacked(x).square().sum().backward()
        opt.step()
    return stacked, opt, x


def test_restart_forgets_whole_seeds_rows_only():
    """``restart`` (the reset operator's optimizer=fresh) gives a seed's rows a new Adam: zero moments,
    step 0, so the next step is a first step; the other seed's state does not move."""
    stacked, opt, x = _trained()
    w = stacked.weight
    before = {k: v.clone() for k, v in opt.state.get(w).items()}
    opt.restart(w, torch.tensor([2, 3]))  # seed 1's rows
    state = opt.state.get(w)
    assert not state["exp_avg"][2:].any() and not state["exp_avg_sq"][2:].any()
    assert torch.equal(state["exp_avg"][:2], before["exp_avg"][:2])
    assert [float(state[f"step.{s}"]) for s in (0, 1)] == [3.0, 0.0]
    assert float(opt.state[stacked.bias]["step.1"]) == 3
    with pytest.raises(ValueError, match="whole seeds"):
        opt.restart(w, torch.tensor([2]))
    # the next step of seed 1's weight rows is a fresh Adam's first step on them
    single = EnsembleLinear(2, 3, 2)
    with torch.no_grad():
        single.weight.copy_(w[2:])
        single.bias.copy_(stacked.bias[2:])
    ref = torch.optim.Adam([{"params": [single.weight], "weight_decay": 1e-3}], lr=1e-2, fused=True)
    opt.zero_grad()
    stacked(x).square().sum().backward()
    opt.step()
    ref.zero_grad()
    single(x[2:]).square().sum().backward()
    ref.step()
    torch.testing.assert_close(w[2:], single.weight, rtol=1e-6, atol=1e-7)


def test_the_state_is_an_optimizers_state_and_a_popped_parameter_starts_anew():
    """``SeedAdam`` is a ``torch.optim.Optimizer``: its ``state`` is Adam's mapping of each parameter to its
    moments (every seed's rows) and each seed's step count, shared while the seeds step together; a parameter
    whose state the reset operator pops starts from zero moments and step 0 at its next step."""
    stacked, opt, x = _trained()
    assert isinstance(opt, torch.optim.Optimizer)
    w, b = stacked.weight, stacked.bias
    assert w in opt.state and len(opt.state) == 2
    entry = opt.state[w]
    assert set(entry) == {"exp_avg", "exp_avg_sq", "step.0", "step.1"}
    assert entry["step.0"] is entry["step.1"] and float(entry["step.0"]) == 3  # together: one step tensor
    assert opt.state.get(torch.zeros(1)) is None
    assert opt.state.pop(w) is not None and opt.state.get(w) is None and b in opt.state
    opt.zero_grad()
    stacked(x).square().sum().backward()
    opt.step()
    assert float(opt.state[w]["step.0"]) == 1 and float(opt.state[b]["step.0"]) == 4


def test_seed_states_are_one_seed_adams_in_the_one_seed_shapes(assert_same_state):
    """A dynamics ensemble's optimizer: each seed's state in the single-run shapes (the log-variance
    bounds' moments ``[1+obs]``), and loading every seed's state gives the same optimizer back."""
    from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble
    from primacy.mbpo.trainer import make_optimizer

    cfg = DynamicsConfig(members=2, elites=1, hidden=[4], precision="fp32")
    model = ProbabilisticEnsemble(3, 2, cfg, seeds=2)
    opt = make_optimizer(model, cfg)
    for active in ([True, True], [True, False]):  # seed 1 stops after one step
        opt.active = active
        opt.zero_grad()
        mean, logvar = model.predict(torch.randn(4, 6, 5))
        (mean.square().sum() + logvar.sum()).backward()
        opt.step()
    names = {id(p): k for k, p in model.named_parameters()}
    keys = [names[id(p)] for g in opt.param_groups for p in g["params"]]
    for s in range(2):
        one = opt.seed_state(s)
        shapes = model.seed_state(s)
        for i, entry in one["state"].items():
            assert entry["exp_avg"].shape == shapes[keys[i]].shape, keys[i]
            assert float(entry["step"]) == (2 if s == 0 else 1)
    assert one["state"][keys.index("max_logvar")]["exp_avg"].shape == (4,)
    again = make_optimizer(model, cfg)
    again.load_seed_states([opt.seed_state(0), opt.seed_state(1)])
    for s in range(2):
        assert_same_state(again.seed_state(s), opt.seed_state(s))
    assert_same_state([again.state[p] for p in again.params], [opt.state[p] for p in opt.params])
