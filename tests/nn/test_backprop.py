"""The fused MLP node (nn/backprop.py) has the gradients autograd gives the module's own forward pass."""

import pytest
import torch
from torch import nn

from primacy.nn.backprop import FusedMLP, UnfusableNetwork
from primacy.nn.ensemble import EnsembleMLP


def _grads(out: torch.Tensor, grad: torch.Tensor, inputs: list[torch.Tensor]) -> list[torch.Tensor]:
    return list(torch.autograd.grad((out * grad).sum(), inputs))


@pytest.mark.parametrize("act", ["relu", "silu", "tanh", "elu"])
@pytest.mark.parametrize("out_features", [1, 2, 5])  # 1 and 2 take the transposed products, 5 the plain ones
def test_gradients_equal_autograd_in_fp32(act: str, out_features: int):
    torch.manual_seed(0)
    net = EnsembleMLP(3, 6, [9, 8], out_features, act, init="uniform")
    x, grad = torch.randn(3, 17, 6, requires_grad=True), torch.randn(3, 17, out_features)
    params = list(net.parameters())
    ref_out = net.mixed(x, "fp32")
    ref = _grads(ref_out, grad, [x, *params])
    out = FusedMLP(net, "net")(x)
    torch.testing.assert_close(out, ref_out, rtol=1e-6, atol=1e-6)
    mine = _grads(out, grad, [x, *params])
    for g, r in zip(mine, ref, strict=True):
        assert g.shape == r.shape
        torch.testing.assert_close(g, r, rtol=1e-5, atol=1e-6)
    assert out.grad_fn is not None and type(out.grad_fn).__name__.startswith("_Node")  # one node, not a chain


def test_gradients_follow_autocast_in_bf16():
    """bf16 hidden layers and an fp32 head, as EnsembleMLP.mixed runs them under autocast: the same values
    to bf16 rounding (a broken cast or a missing activation term is off by far more)."""
    torch.manual_seed(1)
    net = EnsembleMLP(2, 6, [32, 32], 1, "relu", init="uniform")
    x, grad = torch.randn(2, 64, 6, requires_grad=True), torch.randn(2, 64, 1)
    params = list(net.parameters())
    ref_out = net.mixed(x, "bf16")
    ref = _grads(ref_out, grad, [x, *params])
    out = FusedMLP(net, "net")(x, precision="bf16")
    assert out.dtype == torch.float32
    torch.testing.assert_close(out, ref_out, rtol=2e-2, atol=2e-2)
    for g, r in zip(_grads(out, grad, [x, *params]), ref, strict=True):
        assert g.dtype == torch.float32
        assert (g - r).norm() <= 0.02 * r.norm() + 1e-6


def test_an_unused_part_of_the_batch_costs_no_gradient():
    """With ``split``, the rows that no loss uses contribute nothing; the rows used get autograd's gradient."""
    torch.manual_seed(2)
    net = EnsembleMLP(2, 4, [8], 2, "tanh", init="uniform")
    x = torch.randn(2, 10, 4, requires_grad=True)
    grad = torch.randn(2, 4, 2)
    params = list(net.parameters())
    first, second = FusedMLP(net, "net")(x, split=(6, 4))
    assert first.shape == (2, 6, 2) and second.shape == (2, 4, 2)
    mine = _grads(second, grad, [x, *params])
    ref = _grads(net.mixed(x, "fp32")[:, 6:], grad, [x, *params])
    for g, r in zip(mine, ref, strict=True):
        torch.testing.assert_close(g, r, rtol=1e-5, atol=1e-6)
    assert torch.equal(mine[0][:, :6], torch.zeros(2, 6, 4))
    first, second = FusedMLP(net, "net")(x, split=(6, 4))
    both = _grads(first.sum() + second.sum(), torch.ones(()), [x])[0]  # both parts used
    torch.testing.assert_close(both, _grads(net.mixed(x, "fp32").sum(), torch.ones(()), [x])[0])


def test_twin_inputs_in_parts_and_frozen_weights():
    """``obs ‖ act`` given as two parts to the twins of each seed (``repeat=2``), ``weights=False``: the action
    gradient equals autograd's through the expanded input, and no parameter gets a gradient."""
    torch.manual_seed(3)
    net = EnsembleMLP(4, 5 + 2, [16, 16], 1, "relu", init="uniform")  # 2 seeds x twins
    obs, act = torch.randn(2, 9, 5), torch.randn(2, 9, 2, requires_grad=True)
    grad = torch.randn(4, 9, 1)
    q = FusedMLP(net, "critic")(obs, act, weights=False, repeat=2)
    assert q.shape == (4, 9, 1)
    x = torch.cat([obs, act], -1).unsqueeze(1).expand(2, 2, 9, 7).reshape(4, 9, 7)
    ref_q = net.mixed(x, "fp32")
    torch.testing.assert_close(q, ref_q, rtol=1e-6, atol=1e-6)
    torch.testing.assert_close(_grads(q, grad, [act])[0], _grads(ref_q, grad, [act])[0], rtol=1e-5, atol=1e-6)
    q = FusedMLP(net, "critic")(obs, act, weights=False, repeat=2)
    with pytest.raises(RuntimeError, match="does not require grad|not have been used"):
        torch.autograd.grad((q * grad).sum(), [net.head.weight])


def test_no_node_without_a_gradient_to_take():
    net = EnsembleMLP(1, 3, [4], 1, init="uniform")
    fused = FusedMLP(net, "net")
    with torch.no_grad():
        assert fused(torch.randn(1, 2, 3)).grad_fn is None
    net.requires_grad_(False)
    assert fused(torch.randn(1, 2, 3)).grad_fn is None


def test_a_weight_changed_before_backward_is_an_error_not_a_stale_gradient():
    net = EnsembleMLP(1, 3, [4], 1, init="uniform")
    out = FusedMLP(net, "net")(torch.randn(1, 2, 3))
    with torch.no_grad():
        net.head.weight.add_(1.0)
    with pytest.raises(RuntimeError, match="modified by an inplace operation"):
        out.sum().backward()


class _Normed(EnsembleMLP):
    def __init__(self):
        super().__init__(1, 3, [4], 1, init="uniform")
        self.norm = nn.LayerNorm(4)


class _Residual(EnsembleMLP):
    def features(self, x, members=None):
        return super().features(x, members) + 1.0


def test_a_network_it_cannot_differentiate_is_refused_naming_the_layer(monkeypatch):
    with pytest.raises(UnfusableNetwork, match=r"agent\.actor: .*layer 'norm' \(LayerNorm\)"):
        FusedMLP(_Normed(), "agent.actor")
    with pytest.raises(UnfusableNetwork, match=r"overrides features\(\)"):
        FusedMLP(_Residual(1, 3, [4], 1), "agent.critic")
    with pytest.raises(UnfusableNetwork, match=r"layer 'act' \(GELU\)"):
        net = EnsembleMLP(1, 3, [4], 1)
        net.act = nn.GELU()
        FusedMLP(net, "agent.actor")
    with pytest.raises(UnfusableNetwork, match="not a Linear"):
        FusedMLP(nn.Linear(3, 1), "agent.actor")
    # An edit of EnsembleMLP's own forward pass (here: a residual term) is caught by the numeric check.
    original = EnsembleMLP.features
    monkeypatch.setattr(EnsembleMLP, "features", lambda self, x, members=None: original(self, x, members) * 2.0)
    with pytest.raises(UnfusableNetwork, match="computes something the fused MLP path does not"):
        FusedMLP(EnsembleMLP(1, 3, [4], 1), "agent.actor")
