"""The hand-written backward pass of an EnsembleMLP equals autograd's (nn/backprop.py)."""

import pytest
import torch

from primacy.nn import backprop
from primacy.nn.ensemble import EnsembleMLP


def _autograd(net: EnsembleMLP, x: torch.Tensor, grad: torch.Tensor, precision: str):
    x = x.clone().requires_grad_(True)
    out = net.mixed(x, precision)
    net.zero_grad(set_to_none=True)
    (out * grad).sum().backward()
    return out.detach(), [p.grad.clone() for p in net.parameters()], x.grad


@pytest.mark.parametrize("act", ["relu", "silu", "tanh", "elu"])
@pytest.mark.parametrize("out_features", [1, 2, 5])  # 1 and 2 take the transposed products, 5 the plain ones
def test_gradients_equal_autograd_in_fp32(act: str, out_features: int):
    torch.manual_seed(0)
    net = EnsembleMLP(3, 6, [9, 8], out_features, act, init="uniform")
    x, grad = torch.randn(3, 17, 6), torch.randn(3, 17, out_features)
    ref_out, ref_grads, ref_x = _autograd(net, x, grad, "fp32")
    out, tape = backprop.forward(net, x, "fp32")
    torch.testing.assert_close(out, ref_out, rtol=1e-6, atol=1e-6)
    grads, grad_x = backprop.backward(net, tape, grad, input_cols=slice(4, None))
    mine = [g for pair in grads for g in pair]
    assert len(mine) == len(ref_grads)
    for g, r in zip(mine, ref_grads, strict=True):
        assert g.shape == r.shape and g.is_contiguous()
        torch.testing.assert_close(g, r, rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(grad_x, ref_x[..., 4:], rtol=1e-5, atol=1e-6)
    none, only_x = backprop.backward(net, tape, grad, weights=False, input_cols=slice(0, 6))
    assert none is None
    torch.testing.assert_close(only_x, ref_x, rtol=1e-5, atol=1e-6)
    assert backprop.backward(net, tape, grad)[1] is None


def test_gradients_follow_autocast_in_bf16():
    """bf16 hidden layers and an fp32 head, as EnsembleMLP.mixed runs them under autocast: the same values
    to bf16 rounding (a broken cast or a missing activation term is off by far more)."""
    torch.manual_seed(1)
    net = EnsembleMLP(2, 6, [32, 32], 1, "relu", init="uniform")
    x, grad = torch.randn(2, 64, 6), torch.randn(2, 64, 1)
    ref_out, ref_grads, ref_x = _autograd(net, x, grad, "bf16")
    out, tape = backprop.forward(net, x, "bf16")
    assert out.dtype == torch.float32 and tape.inputs[0].dtype == torch.bfloat16
    torch.testing.assert_close(out, ref_out, rtol=2e-2, atol=2e-2)
    grads, grad_x = backprop.backward(net, tape, grad, input_cols=slice(0, 6))
    for g, r in zip([g for pair in grads for g in pair], ref_grads, strict=True):
        assert g.dtype == torch.float32
        assert (g - r).norm() <= 0.02 * r.norm() + 1e-6
    assert (grad_x - ref_x).norm() <= 0.02 * ref_x.norm()


def test_rows_of_a_tape_back_propagate_that_part_of_the_batch():
    torch.manual_seed(2)
    net = EnsembleMLP(2, 4, [8], 2, "tanh", init="uniform")
    x = torch.randn(2, 10, 4)
    grad = torch.randn(2, 10, 2)
    grad[:, :6] = 0.0
    _, tape = backprop.forward(net, x, "fp32")
    full, _ = backprop.backward(net, tape, grad)
    part, _ = backprop.backward(net, tape.rows(slice(6, None)), grad[:, 6:])
    for (fw, fb), (pw, pb) in zip(full, part, strict=True):
        torch.testing.assert_close(pw, fw, rtol=1e-5, atol=1e-6)
        torch.testing.assert_close(pb, fb, rtol=1e-5, atol=1e-6)
