"""SeedAdam: each seed of a seed-axis network stepped as a one-seed Adam would step it, or not at all."""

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
    assert [float(opt.steps[s][0]) for s in (0, 1)] == [4.0, 2.0]
    mine, theirs = opt.seed_state(0), ref.state_dict()
    assert mine["param_groups"] == theirs["param_groups"]  # loads into the one-seed Adam as is
    assert torch.equal(mine["state"][0]["step"], theirs["state"][0]["step"])
    again = SeedAdam(_adam(list(stacked.parameters())), rows=[2, 2], seeds=2)
    again.load_seed_states([opt.seed_state(0), opt.seed_state(1)])
    for i in opt.moments:
        for k in ("exp_avg", "exp_avg_sq"):
            assert torch.equal(again.moments[i][k], opt.moments[i][k])
        assert [float(again.steps[s][i]) for s in (0, 1)] == [float(opt.steps[s][i]) for s in (0, 1)]
