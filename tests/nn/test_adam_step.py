"""adam_step: several fused Adams stepped in one call end bit-identical to each stepping itself."""

import copy

import torch

from primacy.nn.adam_step import adam_step


def _setup(fused: bool = True, lrs: tuple[float, float] = (1e-3, 1e-3)):
    torch.manual_seed(0)
    a = [torch.randn(3, 4, requires_grad=True), torch.randn(3, 1, requires_grad=True)]
    b = [torch.randn(2, requires_grad=True)]
    return a, b, [torch.optim.Adam(a, lr=lrs[0], fused=fused), torch.optim.Adam(b, lr=lrs[1], fused=fused)]


def _grads(gen: torch.Generator, params) -> list[list[torch.Tensor]]:
    return [[torch.randn(p.shape, generator=gen) for p in ps] for ps in params]


def _own_steps(opts, grads) -> None:
    for opt, gs in zip(opts, grads, strict=True):
        for p, g in zip([p for grp in opt.param_groups for p in grp["params"]], gs, strict=True):
            p.grad = g
        opt.step()


def _check(fused: bool, lrs: tuple[float, float]) -> None:
    a, b, opts = _setup(fused, lrs)
    ref_a, ref_b = copy.deepcopy(a), copy.deepcopy(b)
    ref_opts = [torch.optim.Adam(ref_a, lr=lrs[0], fused=fused), torch.optim.Adam(ref_b, lr=lrs[1], fused=fused)]
    gen, ref_gen = torch.Generator().manual_seed(1), torch.Generator().manual_seed(1)
    for step in range(4):
        if step == 2:  # a reset drops one optimizer's state: the next step initialises it as Adam does
            opts[1].state.clear()
            ref_opts[1].state.clear()
        adam_step(opts, _grads(gen, (a, b)))
        _own_steps(ref_opts, _grads(ref_gen, (ref_a, ref_b)))
        for p, r in zip(a + b, ref_a + ref_b, strict=True):
            assert torch.equal(p, r)
    for opt, ref in zip(opts, ref_opts, strict=True):
        for st, rst in zip(opt.state_dict()["state"].values(), ref.state_dict()["state"].values(), strict=True):
            assert all(torch.equal(st[k], rst[k]) for k in ("step", "exp_avg", "exp_avg_sq"))


def test_one_fused_call_equals_each_optimizer_stepping_itself():
    _check(fused=True, lrs=(1e-3, 1e-3))


def test_unfused_or_differing_optimizers_step_themselves():
    _check(fused=False, lrs=(1e-3, 1e-3))
    _check(fused=True, lrs=(1e-3, 3e-4))


def test_the_fused_path_makes_one_kernel_call(monkeypatch):
    a, b, opts = _setup()
    gen = torch.Generator().manual_seed(1)
    adam_step(opts, _grads(gen, (a, b)))  # the first step creates the state
    calls = []
    real = torch._fused_adam_
    monkeypatch.setattr(torch, "_fused_adam_", lambda *args, **kw: calls.append(len(args[0])) or real(*args, **kw))
    adam_step(opts, _grads(gen, (a, b)))
    assert calls == [3]
