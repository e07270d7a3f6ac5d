"""The GEMM floor of `primacy bench`: it finds a step's matrix multiplies, with shapes, once each."""

import torch

from primacy.bench.floor import matmul_floor, profile_step


def test_profile_finds_each_matrix_multiply_of_a_step_once_with_its_shapes():
    w1, w2 = torch.randn(8, 16, requires_grad=True), torch.randn(3, 16, 4)
    x = torch.randn(32, 8)

    def step():
        h = torch.nn.functional.linear(x, w1.t())  # addmm-free mm: [32, 8] @ [8, 16]
        (h.sum()).backward()  # backward: one mm for w1's gradient
        torch.bmm(torch.randn(3, 5, 16), w2)  # [3, 5, 16] @ [3, 16, 4]

    step()
    prof = profile_step(step, torch.device("cpu"))
    names = sorted(n for n, _, _ in prof.matmuls)
    assert names == ["aten::bmm", "aten::mm", "aten::mm"]
    bmm = next(s for n, s, _ in prof.matmuls if n == "aten::bmm")
    assert bmm == [[3, 5, 16], [3, 16, 4]]
    assert prof.flops == 2 * (32 * 8 * 16) * 2 + 2 * 3 * 5 * 16 * 4  # forward and weight-gradient mm, then bmm
    assert prof.ops > len(prof.matmuls)  # the step dispatches more than its multiplies
    assert matmul_floor(prof, torch.device("cpu"), seconds=0.01) > 0
