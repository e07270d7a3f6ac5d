"""StepGraph and prime_adam: what a CUDA-graph capture relies on, checked on CPU; the capture on CUDA."""

import copy

import pytest
import torch

from primacy.agents.sac import SAC, SACConfig
from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble
from primacy.mbpo.trainer import make_optimizer, minibatch_step, train_ensemble
from primacy.nn.step_graph import StepGraph, prime_adam


def cuda(test):
    """A test that needs CUDA: marked ``gpu`` and skipped without one."""
    return pytest.mark.gpu(pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")(test))


def _adam(fused: bool, decay: float = 0.0):
    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(4, 8), torch.nn.ReLU(), torch.nn.Linear(8, 1))
    groups = [{"params": [net[0].weight], "weight_decay": decay}, {"params": [net[0].bias, *net[2].parameters()]}]
    return net, torch.optim.Adam(groups, lr=1e-2, fused=fused)


def _step(net, opt, x):
    opt.zero_grad(set_to_none=True)
    net(x).square().mean().backward()
    opt.step()


@pytest.mark.parametrize("fused", [False, True])
def test_primed_adam_steps_as_a_lazily_initialised_one(fused, assert_same_state):
    x = torch.randn(16, 4)
    a, opt_a = _adam(fused, decay=0.1)
    b, opt_b = _adam(fused, decay=0.1)
    assert prime_adam(opt_b) == 4 and prime_adam(opt_b) == 0
    assert all(p.grad is None for p in b.parameters())
    assert all(float(s["step"]) == 0 and not s["exp_avg"].any() for s in opt_b.state.values())
    assert [g["lr"] for g in opt_b.param_groups] == [1e-2, 1e-2] and opt_b.param_groups[0]["weight_decay"] == 0.1
    assert_same_state(a.state_dict(), b.state_dict())  # priming moved no weight
    for _ in range(3):
        _step(a, opt_a, x)
        _step(b, opt_b, x)
    assert_same_state(a.state_dict(), b.state_dict())
    assert_same_state(opt_a.state_dict(), opt_b.state_dict())


def test_prime_adam_leaves_existing_state_alone():
    net, opt = _adam(True)
    _step(net, opt, torch.randn(16, 4))
    before = copy.deepcopy(opt.state_dict())
    weight = net[0].weight
    opt.state.pop(weight)  # as a reset with optimizer="fresh" forgets one tensor's state
    assert prime_adam(opt) == 1
    after = opt.state_dict()
    ids = {id(p): i for i, p in enumerate(p for g in opt.param_groups for p in g["params"])}
    for p, i in ids.items():
        if p == id(weight):
            assert float(after["state"][i]["step"]) == 0 and not after["state"][i]["exp_avg_sq"].any()
        else:
            assert torch.equal(after["state"][i]["exp_avg"], before["state"][i]["exp_avg"])
            assert float(after["state"][i]["step"]) == 1


def test_on_cpu_the_step_runs_as_is_and_nothing_is_captured():
    calls = []
    graph = StepGraph(lambda x: calls.append(x) or {"y": x * 2}, [], [])
    out = graph(x=torch.ones(3))
    assert calls and torch.equal(out["y"], torch.full((3,), 2.0)) and graph.captures == 0


def test_fingerprint_sees_replaced_state_and_changed_settings_not_in_place_writes():
    agent = SAC(5, 2, SACConfig(hidden=[8, 8]), target_entropy=-2.0)
    batch = {"obs": torch.randn(2, 1, 4, 5), "act": torch.rand(2, 1, 4, 2), "rew": torch.randn(2, 1, 4),
             "next_obs": torch.randn(2, 1, 4, 5), "done": torch.zeros(2, 1, 4)}  # [n, S, B, ...]
    agent.updates(batch)
    graph = agent._graph
    first = graph.fingerprint()
    agent.actor.load_state_dict(copy.deepcopy(agent.actor.state_dict()))  # in place: the graph still holds
    assert graph.fingerprint() == first
    agent.load_state_dict(agent.state_dict())  # new optimizer state tensors
    second = graph.fingerprint()
    assert second != first
    agent.reset_agent([torch.Generator().manual_seed(0)])  # drops the temperature's Adam state
    assert graph.fingerprint() != second
    agent.updates(batch)
    third = graph.fingerprint()
    agent.critic_optim.param_groups[0]["lr"] = 1e-3
    assert graph.fingerprint() != third


@pytest.mark.parametrize("seeds", [1, 2])
def test_sac_updates_equal_the_loop_of_updates(assert_same_state, seeds):
    torch.manual_seed(0)
    a = SAC(5, 2, SACConfig(hidden=[8, 8]), target_entropy=-2.0, seeds=seeds)
    b = SAC(5, 2, SACConfig(hidden=[8, 8]), target_entropy=-2.0, seeds=seeds)
    b.load_state_dict(a.state_dict())
    lead = (3, seeds)  # [n, S, B, ...]
    batch = {"obs": torch.randn(*lead, 4, 5), "act": torch.rand(*lead, 4, 2), "rew": torch.randn(*lead, 4),
             "next_obs": torch.randn(*lead, 4, 5), "done": torch.zeros(*lead, 4)}
    torch.manual_seed(1)
    out_a = a.updates(batch)
    torch.manual_seed(1)
    for i in range(3):
        out_b = b.update({k: v[i] for k, v in batch.items()})
    assert_same_state(a.state_dict(), b.state_dict())
    assert_same_state(out_a, out_b)


def _sac_pair(seeds: int = 1):
    torch.manual_seed(0)
    cfg = SACConfig(hidden=[32, 32])
    eager = SAC(7, 3, cfg, target_entropy=-3.0, device="cuda", seeds=seeds)
    graphed = SAC(7, 3, cfg, target_entropy=-3.0, device="cuda", seeds=seeds, graphs=True)
    graphed.load_state_dict(eager.state_dict())
    return eager, graphed


def _cuda_batch(n: int, seeds: int = 1):
    lead = (n, seeds)  # [n, S, B, ...]
    g = torch.Generator(device="cuda").manual_seed(n)
    r = lambda *s: torch.randn(*lead, 64, *s, device="cuda", generator=g)  # noqa: E731
    return {"obs": r(7), "act": r(3).tanh(), "rew": r(), "next_obs": r(7), "done": (r() > 1.5).float()}


def _close(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _close(a[k], b[k])
    elif torch.is_tensor(a):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    elif isinstance(a, list | tuple):
        for x, y in zip(a, b, strict=True):
            _close(x, y)
    else:
        assert a == b


@cuda
@pytest.mark.parametrize("seeds", [1, 2])
def test_graphed_sac_updates_follow_the_eager_ones_through_a_reset_and_a_load(seeds):
    eager, graphed = _sac_pair(seeds)
    rng = torch.cuda.get_rng_state()

    def both(n):
        torch.cuda.set_rng_state(rng)
        out_e = eager.updates(_cuda_batch(n, seeds))
        torch.cuda.set_rng_state(rng)
        out_g = graphed.updates(_cuda_batch(n, seeds))
        _close(out_e, out_g)
        _close(eager.state_dict(), graphed.state_dict())

    for _ in range(3):
        both(4)
    assert graphed._graph.captures == 1
    both(2)  # another shape: its own graph
    assert graphed._graph.captures == 2
    eager.reset_agent([torch.Generator(device="cuda").manual_seed(3 + s) for s in range(seeds)])
    graphed.reset_agent([torch.Generator(device="cuda").manual_seed(3 + s) for s in range(seeds)])
    both(4)
    both(4)
    assert graphed._graph.captures == 3
    state = eager.state_dict()
    eager.load_state_dict(state)
    graphed.load_state_dict(state)
    both(4)
    assert graphed._graph.captures == 4


@cuda
@pytest.mark.parametrize("seeds", [1, 2])
def test_graphed_model_step_follows_the_eager_one(seeds):
    cfg = DynamicsConfig(members=3, elites=2, hidden=[32, 32], batch_size=64)
    torch.manual_seed(0)
    models = [ProbabilisticEnsemble(5, 2, cfg, seeds=seeds).cuda() for _ in range(2)]
    models[1].load_state_dict(models[0].state_dict())
    optims = [make_optimizer(m, cfg) for m in models]
    eager = minibatch_step(models[0], optims[0], cfg)
    graph = StepGraph(minibatch_step(models[1], optims[1], cfg), [models[1]], [optims[1]])
    for i in range(5):
        g = torch.Generator(device="cuda").manual_seed(i)
        x = torch.randn(3 * seeds, 64, 7, device="cuda", generator=g)
        y = torch.randn(3 * seeds, 64, 6, device="cuda", generator=g)
        _close(eager(x=x, y=y), graph(x=x, y=y))
        _close(models[0].state_dict(), models[1].state_dict())
        for s in range(seeds):  # moments and each seed's step count (the warm-up leaves no step behind)
            _close(optims[0].seed_state(s), optims[1].seed_state(s))
    assert graph.captures == 1 and all(not g["capturable"] for g in optims[1].param_groups)


@cuda
def test_graphed_model_training_follows_the_eager_one():
    """train_ensemble with its StepGraph trains two seeds (which stop at different epochs) as the eager one."""
    cfg = DynamicsConfig(members=3, elites=2, hidden=[32, 32], batch_size=64, patience=2, precision="fp32")
    torch.manual_seed(0)
    models = [ProbabilisticEnsemble(5, 2, cfg, seeds=2).cuda() for _ in range(2)]
    models[1].load_state_dict(models[0].state_dict())
    optims = [make_optimizer(m, cfg) for m in models]
    graph = StepGraph(minibatch_step(models[1], optims[1], cfg), [models[1]], [optims[1]])

    def data(s: int, noise: float) -> dict[str, torch.Tensor]:
        g = torch.Generator().manual_seed(s)
        obs, act = torch.randn(640, 5, generator=g), torch.randn(640, 2, generator=g)
        nxt = 0.9 * obs + 0.3 * act.sum(-1, keepdim=True) + noise * torch.randn(640, 5, generator=g)
        return {k: v.cuda() for k, v in {"obs": obs, "act": act, "rew": obs.sum(-1), "next_obs": nxt}.items()}

    for event in range(2):
        batches = [data(2 * event, 0.05), data(2 * event + 1, 0.5)]
        stats = [train_ensemble(m, o, batches, cfg, [torch.Generator().manual_seed(event + s) for s in range(2)],
                                graph=gr) for m, o, gr in zip(models, optims, (None, graph), strict=True)]
        for eager, graphed in zip(*stats, strict=True):
            assert eager["epochs"] == graphed["epochs"] and eager["updates"] == graphed["updates"]
            assert graphed["holdout_mse"] == pytest.approx(eager["holdout_mse"], rel=1e-4)
        _close(models[0].state_dict(), models[1].state_dict())
        for s in range(2):
            _close(optims[0].seed_state(s), optims[1].seed_state(s))
    assert graph.captures >= 1


@pytest.mark.parametrize("seeds", [1, 2])
def test_a_seed_adam_shows_the_graph_its_whole_state(seeds):
    """What a capture of the model step relies on, checked on CPU: StepGraph reads SeedAdam's state as a
    torch Adam's (``p in state``, ``state[p]``, ``state.values()``), with every seed's step counts among
    the tensors its warm-up restores, and prime_adam leaves the state of a first step that has not run."""
    cfg = DynamicsConfig(members=3, elites=2, hidden=[8, 8], batch_size=4, precision="fp32")
    torch.manual_seed(0)
    models = [ProbabilisticEnsemble(5, 2, cfg, seeds=seeds) for _ in range(2)]
    models[1].load_state_dict(models[0].state_dict())
    optims = [make_optimizer(m, cfg) for m in models]
    graph = StepGraph(minibatch_step(models[1], optims[1], cfg), [models[1]], [optims[1]])
    params = len(list(models[1].parameters()))
    assert len(graph.state_tensors()) == params + len(list(models[1].buffers()))  # no state yet
    empty = graph.fingerprint()
    assert prime_adam(optims[1]) == params and prime_adam(optims[1]) == 0
    assert all(float(st[f"step.{s}"]) == 0 for st in optims[1].state.values() for s in range(seeds))
    assert not any(st[k].any() for st in optims[1].state.values() for k in ("exp_avg", "exp_avg_sq"))
    p = models[1].net.head.weight
    assert p in optims[1].state and set(optims[1].state[p]) == {"exp_avg", "exp_avg_sq",
                                                                 *(f"step.{s}" for s in range(seeds))}
    steps = [optims[1].state[p][f"step.{s}"] for s in range(seeds)]
    assert all(any(t is u for u in graph.state_tensors()) for t in steps)  # restored after the warm-up
    assert graph.fingerprint() != empty
    eager = [minibatch_step(m, o, cfg) for m, o in zip(models, optims, strict=True)]
    for i in range(3):  # the primed optimizer steps as the lazily initialised one
        g = torch.Generator().manual_seed(i)
        x, y = torch.randn(3 * seeds, 4, 7, generator=g), torch.randn(3 * seeds, 4, 6, generator=g)
        _close(eager[0](x=x, y=y), eager[1](x=x, y=y))
    _close(models[0].state_dict(), models[1].state_dict())
    for s in range(seeds):
        _close(optims[0].seed_state(s), optims[1].seed_state(s))
    optims[1].state.pop(p)  # as a reset with optimizer="fresh" forgets one tensor's state
    assert p not in optims[1].state and prime_adam(optims[1]) == 1


SYNC_OPS = {"aten::_local_scalar_dense", "aten::item", "aten::nonzero", "aten::masked_select", "aten::unique",
            "aten::_unique2", "aten::is_nonzero", "aten::equal"}


def _ops(fn) -> set[str]:
    """The ops ``fn`` dispatches, less those inside fused Adam: its CPU kernel reads the step count
    on the host, where that is free; the CUDA kernel reads it on the device."""
    with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as prof:
        fn()

    def in_fused_adam(e) -> bool:
        while e is not None:
            if e.name == "aten::_fused_adam_":
                return True
            e = e.cpu_parent
        return False

    return {e.name for e in prof.events() if not in_fused_adam(e)}


@pytest.mark.parametrize("seeds", [1, 2])
def test_the_captured_steps_never_read_a_tensor_on_the_host(seeds):
    """What a capture forbids, checked on CPU: every read of a tensor's value by the host (``.item()``,
    ``bool(t)``, data-dependent shapes) dispatches one of these ops."""
    agent = SAC(5, 2, SACConfig(hidden=[8, 8]), target_entropy=-2.0, seeds=seeds)
    lead = (3, seeds)  # [n, S, B, ...]
    batch = {"obs": torch.randn(*lead, 4, 5), "act": torch.rand(*lead, 4, 2), "rew": torch.randn(*lead, 4),
             "next_obs": torch.randn(*lead, 4, 5), "done": torch.zeros(*lead, 4)}
    agent.updates(batch)  # Adam's lazy state is made on the first step, outside any capture
    ops = _ops(lambda: agent.updates(batch))
    assert "aten::addmm" in ops or "aten::baddbmm" in ops  # the profiler saw the step
    assert not ops & SYNC_OPS
    assert "aten::_local_scalar_dense" in _ops(lambda: agent.alpha.sum().item())  # and would see a read

    cfg = DynamicsConfig(members=3, elites=2, hidden=[8, 8], batch_size=4)
    model = ProbabilisticEnsemble(5, 2, cfg, seeds=seeds)
    step = minibatch_step(model, make_optimizer(model, cfg), cfg)
    x, y = torch.randn(3 * seeds, 4, 7), torch.randn(3 * seeds, 4, 6)
    step(x=x, y=y)
    ops = _ops(lambda: step(x=x, y=y))
    assert "aten::baddbmm" in ops and not ops & SYNC_OPS
