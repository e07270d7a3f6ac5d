"""Plasticity diagnostics against constructed networks with known answers."""

import math

import torch

from primacy.metrics.plasticity import (
    dormant_fraction,
    effective_rank,
    hidden_activations,
    parameter_norm,
    plasticity,
)
from primacy.nn.ensemble import EnsembleMLP


def test_dead_relu_units_are_dormant():
    net = EnsembleMLP(2, 3, [8, 8], 1, act="relu")
    with torch.no_grad():
        net.hidden[0].bias[:, :, :3] = -1e6  # 3 of 8 units of layer 0 never fire, in both members
        net.hidden[1].bias[1, :, :4] = -1e6  # 4 of 8 units of layer 1, member 1 only
    x = torch.randn(512, 3)
    acts = [net.act(net.hidden[0](x.expand(2, 512, 3)))]
    acts.append(net.act(net.hidden[1](acts[0])))
    # member 0: 3 of 16 (and maybe more by chance, so bound below); member 1: 7 of 16
    frac = dormant_fraction(acts, threshold=0.0)
    assert (3 + 7) / 32 <= frac <= (3 + 7 + 2) / 32
    assert math.isclose(plasticity(net, x, 0.0)["dormant"], frac)
    # `members` (the rows of one seed): member 0 alone has 3 of 16 dormant, member 1 alone 7 of 16
    one = plasticity(net, x, 0.0, members=torch.tensor([1]))
    assert 7 / 16 <= one["dormant"] <= 9 / 16
    assert math.isclose(one["dormant"], dormant_fraction([a[1:] for a in acts], 0.0))
    assert math.isclose(plasticity(net, x, 0.0, members=torch.tensor([0]))["dormant"],
                        dormant_fraction([a[:1] for a in acts], 0.0))
    sel = hidden_activations(net, x, members=torch.tensor([1]))
    assert [h.shape for h in sel] == [(1, 512, 8)] * 2
    assert all(torch.equal(h, a[1:]) for h, a in zip(sel, acts, strict=True))
    assert math.isclose(one["param_norm"], parameter_norm(net, torch.tensor([1])))
    assert math.isclose(one["srank"], effective_rank(acts[-1][1:]))


def test_effective_rank_of_a_rank_k_matrix():
    torch.manual_seed(0)
    low = torch.randn(200, 3) @ torch.randn(3, 16)
    assert effective_rank(low) == 3
    full = torch.randn(2, 400, 16)
    assert effective_rank(full) > 12


def test_parameter_norm_by_hand():
    lin = torch.nn.Linear(2, 1)
    with torch.no_grad():
        lin.weight.copy_(torch.tensor([[3.0, 0.0]]))
        lin.bias.fill_(4.0)
    assert math.isclose(parameter_norm(lin), 5.0)
    # `members`: the rows of each parameter (a member axis), e.g. one seed's members
    net = EnsembleMLP(3, 2, [4], 1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
            p[1] = 1.0  # member 1: every parameter 1
            p[2] = 2.0
    per_member = sum(p[0].numel() for p in net.parameters())
    assert math.isclose(parameter_norm(net, torch.tensor([1])), math.sqrt(per_member), rel_tol=1e-6)
    assert math.isclose(parameter_norm(net, torch.tensor([1, 2])), math.sqrt(5 * per_member), rel_tol=1e-6)
    assert math.isclose(parameter_norm(net), math.sqrt(5 * per_member), rel_tol=1e-6)
