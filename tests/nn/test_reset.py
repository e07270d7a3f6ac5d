import math

import pytest
import torch
from torch import nn

from primacy.nn.ensemble import EnsembleLinear, EnsembleMLP
from primacy.nn.init import set_initialiser
from primacy.nn.reset import OptimizerReset, ResetReport, ResetSpec, reset_

M, IN, OUT, HIDDEN = 7, 5, 3, (16, 16, 16, 16)


class Dynamics(nn.Module):
    """An ensemble with a non-layer parameter and a buffer, like the dynamics model."""

    def __init__(self, init: str = "trunc_normal"):
        super().__init__()
        self.net = EnsembleMLP(M, IN, HIDDEN, OUT, init=init)
        self.max_logvar = nn.Parameter(torch.full((1, OUT), 0.5))
        self.register_buffer("obs_mean", torch.randn(IN))

    def reset_layers(self) -> list[tuple[str, nn.Module]]:
        return [(f"net.{n}", layer) for n, layer in self.net.reset_layers()]

    def sample_init(self, generator=None) -> dict[str, torch.Tensor]:  # its own parameter's initial value
        return {"max_logvar": torch.full_like(self.max_logvar, 0.5)}


def perturbed(module: nn.Module) -> nn.Module:
    """Move every parameter away from its init, as training would."""
    with torch.no_grad():
        for p in module.parameters():
            p.add_(torch.randn_like(p))
    return module


def snapshot(module: nn.Module) -> dict[str, torch.Tensor]:
    return {k: v.clone() for k, v in module.state_dict().items()}


def clone(g: torch.Generator) -> torch.Generator:
    return torch.Generator().set_state(g.get_state())


def changed(before: dict[str, torch.Tensor], module: nn.Module) -> set[str]:
    return {k for k, v in module.state_dict().items() if not torch.equal(v, before[k])}


def test_outside_target_is_bit_identical(generator):
    model = perturbed(Dynamics())
    before = snapshot(model)
    report = reset_(model, ResetSpec("last:2", members=[1, 4]), generator)
    after = model.state_dict()
    for k in ("net.hidden.0.weight", "net.hidden.1.bias", "net.head.weight", "net.head.bias", "max_logvar", "obs_mean"):
        assert torch.equal(after[k], before[k]), k
    keep = [i for i in range(M) if i not in (1, 4)]
    for layer in ("net.hidden.2", "net.hidden.3"):
        for p in ("weight", "bias"):
            k = f"{layer}.{p}"
            assert torch.equal(after[k][keep], before[k][keep]), k
            assert not torch.equal(after[k][[1, 4]], before[k][[1, 4]]), k
    assert report.layers == ("net.hidden.2", "net.hidden.3") and report.members == (1, 4)
    assert report.numel == 2 * 2 * (16 * 16 + 16)  # layers × members × (weight + bias)


@pytest.mark.parametrize("members", ["all", [0, 5]])
def test_fresh_values_are_the_layers_own_init(generator, members):
    net = perturbed(EnsembleMLP(M, IN, HIDDEN, OUT))
    g = clone(generator)
    expected = [net.hidden[i].sample_init(g) for i in (2, 3)]
    reset_(net, ResetSpec("last:2", members=members), generator)
    rows = list(range(M)) if members == "all" else members
    for i, exp in zip((2, 3), expected, strict=True):
        assert torch.equal(net.hidden[i].weight[rows], exp["weight"][rows])
        assert torch.equal(net.hidden[i].bias[rows], exp["bias"][rows])


def test_fresh_values_have_the_init_distribution(generator):
    width = 256
    trunc = EnsembleLinear(4, width, width, init="trunc_normal")
    unif = EnsembleLinear(4, width, width, init="uniform")
    for layer in (trunc, unif):
        with torch.no_grad():
            layer.weight.fill_(3.0)
            layer.bias.fill_(3.0)
        reset_(layer, ResetSpec("all"), generator)
    std = 1 / (2 * math.sqrt(width))
    # A normal truncated at ±2σ keeps this fraction of its standard deviation.
    pdf2, mass = math.exp(-2) / math.sqrt(2 * math.pi), math.erf(2 / math.sqrt(2))
    kept = math.sqrt(1 - 4 * pdf2 / mass)
    assert trunc.weight.std().item() == pytest.approx(std * kept, rel=0.02)
    assert trunc.weight.abs().max().item() <= 2 * std and torch.equal(trunc.bias, torch.zeros_like(trunc.bias))
    bound = 1 / math.sqrt(width)
    assert unif.weight.abs().max().item() <= bound and unif.bias.abs().max().item() <= bound
    assert unif.weight.std().item() == pytest.approx(bound / math.sqrt(3), rel=0.02)


def test_alpha_blends_old_and_fresh(generator):
    net = perturbed(EnsembleMLP(M, IN, HIDDEN, OUT))
    before = snapshot(net)
    report = reset_(net, ResetSpec("all", alpha=0.0), clone(generator))
    assert changed(before, net) == set() and report.numel == 0
    assert report.describe().startswith("reset nothing")

    fresh = net.hidden[3].sample_init(clone(generator))
    reset_(net, ResetSpec("hidden.3", alpha=1.0), clone(generator))
    assert torch.equal(net.hidden[3].weight, fresh["weight"]) and torch.equal(net.hidden[3].bias, fresh["bias"])

    net.load_state_dict(before)
    reset_(net, ResetSpec("hidden.3", alpha=0.8), clone(generator))
    blend = 0.2 * before["hidden.3.weight"] + 0.8 * fresh["weight"]
    torch.testing.assert_close(net.hidden[3].weight, blend)
    torch.testing.assert_close(net.hidden[3].bias, 0.2 * before["hidden.3.bias"])  # trunc_normal: fresh bias is 0
    assert changed(before, net) == {"hidden.3.weight", "hidden.3.bias"}


def test_member_count_is_reproducible_from_the_seed():
    def pick(seed: int) -> tuple[int, ...]:
        net = perturbed(EnsembleMLP(M, IN, HIDDEN, OUT))
        before = snapshot(net)
        report = reset_(net, ResetSpec("last:1", members=3), torch.Generator().manual_seed(seed))
        rows = [i for i in range(M) if not torch.equal(net.hidden[3].weight[i], before["hidden.3.weight"][i])]
        assert tuple(rows) == report.members
        return report.members

    picks = [pick(s) for s in range(4)]
    assert all(len(set(p)) == 3 and all(0 <= i < M for i in p) for p in picks)
    assert picks[0] == pick(0) and len(set(picks)) > 1
    net = EnsembleMLP(M, IN, HIDDEN, OUT)
    assert reset_(net, ResetSpec("last:1", members="3"), torch.Generator().manual_seed(0)).members == picks[0]
    assert reset_(net, ResetSpec("last:1", members="3,")).members == (3,)


@pytest.mark.parametrize(
    "layers, expected",
    [
        ("first:2", ["hidden.0", "hidden.1"]),
        ("last:2", ["hidden.2", "hidden.3"]),
        ("hidden.0,head", ["hidden.0", "head"]),
        (["head", "hidden.1"], ["head", "hidden.1"]),
        ("hidden", ["hidden.0", "hidden.1", "hidden.2", "hidden.3"]),
        ("all", ["hidden.0", "hidden.1", "hidden.2", "hidden.3", "head"]),
    ],
)
def test_layer_selection(generator, layers, expected):
    net = perturbed(EnsembleMLP(M, IN, HIDDEN, OUT))
    before = snapshot(net)
    report = reset_(net, ResetSpec(layers), generator)
    assert list(report.layers) == expected
    assert changed(before, net) == {f"{n}.weight" for n in expected} | {f"{n}.bias" for n in expected}


def test_random_layers_are_distinct_and_seeded():
    def pick(seed: int) -> tuple[str, ...]:
        net = EnsembleMLP(M, IN, HIDDEN, OUT)
        before = snapshot(net)
        report = reset_(net, ResetSpec("random:2"), torch.Generator().manual_seed(seed))
        assert changed(before, net) == {f"{n}.weight" for n in report.layers}  # trunc_normal bias stays 0
        return report.layers

    picks = [pick(s) for s in range(5)]
    assert all(len(set(p)) == 2 and "head" not in p and list(p) == sorted(p) for p in picks)
    assert picks[1] == pick(1) and len(set(picks)) > 1


def _fused_ok() -> bool:
    try:
        torch.optim.Adam([nn.Parameter(torch.zeros(1))], fused=True)
    except (RuntimeError, ValueError):
        return False
    return True


@pytest.mark.parametrize(
    "fused, amsgrad",
    [
        (False, False),
        (False, True),
        pytest.param(True, True, marks=pytest.mark.skipif(not _fused_ok(), reason="no fused")),
    ],
)
def test_optimizer_moments_of_reset_entries(generator, fused, amsgrad):
    model = Dynamics()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, amsgrad=amsgrad, fused=fused)
    for _ in range(3):
        opt.zero_grad()
        model.net(torch.randn(M, 8, IN)).square().mean().add(model.max_logvar.sum()).backward()
        opt.step()
    before = {p: {k: v.clone() for k, v in s.items()} for p, s in opt.state.items()}
    keys = ["exp_avg", "exp_avg_sq"] + (["max_exp_avg_sq"] if amsgrad else [])
    report = reset_(model, ResetSpec("last:2", members=[2, 6]), generator, optimizer=opt)
    assert report.optimizer_reset and "moments zeroed" in report.describe()
    target = {model.net.hidden[i].weight for i in (2, 3)} | {model.net.hidden[i].bias for i in (2, 3)}
    keep = [i for i in range(M) if i not in (2, 6)]
    for p, state in opt.state.items():
        assert torch.equal(state["step"], before[p]["step"])
        for k in keys:
            if p in target:
                assert not state[k][[2, 6]].any() and torch.equal(state[k][keep], before[p][k][keep])
            else:
                assert torch.equal(state[k], before[p][k])
    opt.step()  # still a valid optimizer

    kept = reset_(model, ResetSpec("all", optimizer="keep"), generator, optimizer=opt)
    assert not kept.optimizer_reset and "moments untouched" in kept.describe()
    for p in target:
        assert opt.state[p]["exp_avg"][[2, 6]].any()


def test_check_rejects_impossible_specs():
    with pytest.raises(ValueError, match="layers=last:9 asks for 9 layers but the model has 4 hidden layers"):
        ResetSpec("last:9").check(num_layers=4, num_members=7)
    with pytest.raises(ValueError, match="asks for 8 members but the model has 7"):
        ResetSpec(members=8).check(num_layers=4, num_members=7)
    with pytest.raises(ValueError, match="names member 9 but the model has 7 members"):
        ResetSpec(members="0,9").check(num_layers=4, num_members=7)
    ResetSpec("random:4", members=[0, 6]).check(num_layers=4, num_members=7)


@pytest.mark.parametrize(
    "spec, match",
    [
        (ResetSpec("first:5"), "asks for 5 layers but the model has 4 hidden layers"),
        (ResetSpec(members=8), "asks for 8 members"),
        (ResetSpec(members=[7]), "names member 7"),
        (ResetSpec("hidden.0,nope"), "no submodule 'nope'"),
        (ResetSpec("act"), "holds no layer with parameters"),
    ],
)
def test_reset_rejects_impossible_specs_and_writes_nothing(generator, spec, match):
    net = EnsembleMLP(M, IN, HIDDEN, OUT)
    before = snapshot(net)
    with pytest.raises(ValueError, match=match):
        reset_(net, spec, generator)
    assert changed(before, net) == set()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"layers": "last:x"}, "K must be a positive integer"),
        ({"layers": "last:0"}, "K must be a positive integer"),
        ({"layers": "middle:2"}, "unknown selector 'middle'"),
        ({"layers": []}, "use last:K"),
        ({"members": "a,b"}, "members="),
        ({"members": 0}, "count must be >= 1"),
        ({"members": [1, 1]}, "distinct"),
        ({"alpha": 1.5}, r"alpha must be in \[0, 1\]"),
        ({"alpha": float("nan")}, "alpha"),
        ({"optimizer": "zero"}, "optimizer must be 'auto', 'reset', 'keep' or 'fresh'"),
        ({"optimizer": "fresh", "members": 3}, "optimizer=fresh restarts whole tensors"),
    ],
)
def test_bad_syntax_is_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ResetSpec(**kwargs)


def test_plain_sequential_of_linear(generator):
    net = perturbed(nn.Sequential(nn.Linear(4, 64), nn.ReLU(), nn.Linear(64, 64), nn.ReLU(), nn.Linear(64, 2)))
    opt = torch.optim.Adam(net.parameters())
    net(torch.randn(8, 4)).sum().backward()
    opt.step()
    before = snapshot(net)
    g = clone(generator)
    bound = 1 / math.sqrt(64)
    expected = [torch.empty(s).uniform_(-bound, bound, generator=g) for s in [(64, 64), (64,), (2, 64), (2,)]]
    report = reset_(net, ResetSpec("last:2"), generator, optimizer=opt)
    assert report.layers == ("2", "4") and report.members == ()
    assert changed(before, net) == {"2.weight", "2.bias", "4.weight", "4.bias"}
    for p, exp in zip([net[2].weight, net[2].bias, net[4].weight, net[4].bias], expected, strict=True):
        assert torch.equal(p, exp) and not opt.state[p]  # the default: a new optimizer state for them
    assert opt.state[net[0].weight]["exp_avg"].any()
    assert reset_(net, ResetSpec("all"), generator).layers == ("0", "2", "4")
    with pytest.raises(ValueError, match="needs a member axis"):
        reset_(net, ResetSpec("last:1", members=1), generator)
    with pytest.raises(ValueError, match="asks for 4 layers but the model has 3 linear layers"):
        reset_(net, ResetSpec("last:4"), generator)


def test_report_describe():
    report = ResetReport(("hidden.2", "hidden.3"), tuple(range(7)), 1.0, True, 123456)
    assert report.describe() == (
        "reset hidden.2,hidden.3 of members 0-6 (alpha=1.0, optimizer moments zeroed, 123456 entries)"
    )
    assert "members 0-2,5" in ResetReport(("head",), (0, 1, 2, 5), 0.8, False, 10).describe()


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_cuda_matches_cpu():
    cpu = perturbed(EnsembleMLP(M, IN, HIDDEN, OUT))
    gpu = EnsembleMLP(M, IN, HIDDEN, OUT).cuda()
    gpu.load_state_dict(cpu.state_dict())
    spec = ResetSpec("random:2", members=3, alpha=0.8)
    a = reset_(cpu, spec, torch.Generator().manual_seed(1))
    b = reset_(gpu, spec, torch.Generator().manual_seed(1))
    assert a == b
    for k, v in cpu.state_dict().items():
        torch.testing.assert_close(gpu.state_dict()[k].cpu(), v)


def _torch_default(layer: nn.Module, seed: int) -> dict[str, torch.Tensor]:
    """What each layer type's own init draws, written out by hand with one generator."""
    g = torch.Generator().manual_seed(seed)
    params = dict(layer.named_parameters(recurse=False))
    if isinstance(layer, nn.LayerNorm):
        return {"weight": torch.ones_like(params["weight"]), "bias": torch.zeros_like(params["bias"])}
    if isinstance(layer, nn.GRU | nn.GRUCell):
        bound = 1 / math.sqrt(layer.hidden_size)
    else:  # Linear, Conv2d, ConvTranspose2d: fan_in = weight.shape[1] * kernel size
        w = params["weight"]
        bound = 1 / math.sqrt(w.shape[1] * math.prod(w.shape[2:]))
    return {k: torch.empty(p.shape).uniform_(-bound, bound, generator=g) for k, p in params.items()}


@pytest.mark.parametrize(
    "layer",
    [nn.Linear(6, 4), nn.Conv2d(3, 8, 4, stride=2), nn.ConvTranspose2d(8, 3, 4), nn.GRU(5, 7), nn.GRUCell(5, 7),
     nn.LayerNorm(9)],
    ids=["linear", "conv2d", "convtranspose2d", "gru", "grucell", "layernorm"],
)
def test_each_layer_type_draws_from_its_own_initialiser(layer):
    perturbed(layer)
    report = reset_(layer, ResetSpec("all"), torch.Generator().manual_seed(3))
    expected = _torch_default(layer, 3)
    for k, p in layer.named_parameters():
        assert torch.equal(p, expected[k]), k
    assert report.numel == sum(p.numel() for p in layer.parameters())


def test_a_parameterised_layer_without_initialiser_raises_and_writes_nothing():
    class Odd(nn.Module):
        def __init__(self):
            super().__init__()
            self.scale = nn.Parameter(torch.ones(3))

    net = nn.Sequential(nn.Linear(3, 3), Odd())
    before = snapshot(net)
    with pytest.raises(ValueError, match="Odd with parameters and no initialiser"):
        reset_(net, ResetSpec("all"))
    with pytest.raises(ValueError, match="no initialiser"):
        reset_(net, ResetSpec("last:1"))
    assert changed(before, net) == set()
    set_initialiser(net[1], lambda m, g: {"scale": torch.full_like(m.scale, 2.0)})
    perturbed(net)
    reset_(net, ResetSpec("all"))
    assert torch.equal(net[1].scale, torch.full((3,), 2.0))


def test_a_registered_initialiser_overrides_the_type_default():
    layer = set_initialiser(nn.Linear(4, 4), lambda m, g: {"weight": torch.eye(4), "bias": torch.zeros(4)})
    perturbed(layer)
    reset_(layer, ResetSpec("all"))
    assert torch.equal(layer.weight, torch.eye(4)) and not layer.bias.any()


def test_optimizer_fresh_restarts_moments_and_step_counters(generator):
    net = EnsembleMLP(M, IN, HIDDEN, OUT)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    for _ in range(3):
        opt.zero_grad()
        net(torch.randn(M, 8, IN)).square().mean().backward()
        opt.step()
    report = reset_(net, ResetSpec("last:2", optimizer="fresh"), generator, optimizer=opt)
    assert report.fresh and "optimizer state restarted" in report.describe()
    reset_params = {p for i in (2, 3) for p in net.hidden[i].parameters()}
    for p in net.parameters():
        assert (p in opt.state) == (p not in reset_params)
    opt.zero_grad()
    net(torch.randn(M, 8, IN)).square().mean().backward()
    opt.step()
    for p in net.parameters():
        assert float(opt.state[p]["step"]) == (1.0 if p in reset_params else 4.0)
    with pytest.raises(ValueError, match="optimizer=fresh"):
        ResetSpec("last:1", members=[0, 1], optimizer="fresh")


def test_the_sac_agent_reset_goes_through_the_operator(monkeypatch):
    import primacy.agents.sac as sac

    calls = []
    real = sac.reset_
    monkeypatch.setattr(sac, "reset_", lambda *a, **kw: calls.append(a[1]) or real(*a, **kw))
    agent = sac.SAC(4, 2, sac.SACConfig(hidden=[8]), target_entropy=-2.0, seeds=2)
    batch = {"obs": torch.randn(2, 8, 4), "act": torch.rand(2, 8, 2) * 2 - 1, "rew": torch.randn(2, 8),
             "next_obs": torch.randn(2, 8, 4), "done": torch.zeros(2, 8)}
    agent.update(batch)
    agent.reset_agent([torch.Generator().manual_seed(0), torch.Generator().manual_seed(1)])
    assert [s.layers for s in calls] == ["all"] * 4  # each seed's actor and critics
    assert not (agent.actor_optim.state or agent.critic_optim.state or agent.alpha_optim.state)  # as if rebuilt
    one = sac.SAC(4, 2, sac.SACConfig(hidden=[8]), target_entropy=-2.0)
    one.reset_agent([torch.Generator().manual_seed(1)])  # seed 1's draws are its own agent's
    assert torch.equal(agent.actor.head.weight[1], one.actor.head.weight[0])
    assert torch.equal(agent.critic.hidden[0].weight[2:], one.critic.hidden[0].weight)


def test_the_default_gives_whole_reset_tensors_a_new_optimizer_state_and_members_zeroed_moments(generator):
    """``optimizer=auto``: the first Adam step after a whole-tensor reset moves each entry by about lr (a new
    optimizer, as Nikishin et al.'s reset code re-creates it); ``reset`` keeps the step count, so ~3.2·lr."""
    assert ResetSpec().optimizer is OptimizerReset.auto

    def first_step_after(spec):
        torch.manual_seed(0)
        net = EnsembleMLP(M, IN, HIDDEN, OUT)
        opt = torch.optim.Adam(net.parameters(), lr=1e-3)
        for _ in range(2000):  # bias correction ~1 by now
            opt.zero_grad()
            net(torch.randn(M, 8, IN)).square().mean().backward()
            opt.step()
        reset_(net, spec, torch.Generator().manual_seed(1), optimizer=opt)
        w = net.hidden[3].weight
        before = w.detach().clone()
        opt.zero_grad()
        (1e3 * net(torch.randn(M, 8, IN)).square().mean()).backward()  # gradients far above Adam's eps
        opt.step()
        return (w.detach() - before).abs(), w.grad, opt

    auto, grad, opt = first_step_after(ResetSpec("last:2"))
    moved = auto[grad != 0]
    assert float(moved.max()) <= 1e-3 * (1 + 1e-4) and float(moved.median()) > 0.9e-3  # |Δ| = lr·|g|/(|g|+ε)
    assert float(opt.state[next(iter(opt.state))]["step"]) > 2000  # untouched layers keep their count
    kept_count, _, _ = first_step_after(ResetSpec("last:2", optimizer="reset"))
    assert float(kept_count[grad != 0].median()) > 2.5e-3  # (1 - β1) / sqrt(1 - β2) ≈ 3.16 lr, t ≈ 2000
    # part of the members: one step count per tensor, so their moments are zeroed and the count kept
    net = EnsembleMLP(M, IN, HIDDEN, OUT)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    net(torch.randn(M, 8, IN)).square().mean().backward()
    opt.step()
    report = reset_(net, ResetSpec("last:1", members=[0, 1]), generator, optimizer=opt)
    assert not report.fresh and "moments zeroed" in report.describe()
    assert not opt.state[net.hidden[3].weight]["exp_avg"][[0, 1]].any()
    assert float(opt.state[net.hidden[3].weight]["step"]) == 1.0


def test_mbpo_and_dreamer_resets_default_to_the_new_optimizer_state():
    from primacy.config import build_config

    for algo, env in (("mbpo", "Hopper-v5"), ("dreamer", "dmc/cartpole-balance")):
        cfg = build_config(algo, [f"env={env}", "reset.target=model"], check=False)
        assert cfg.reset.optimizer is OptimizerReset.auto, algo


def test_last_hidden_layer_and_head_with_torchs_default_init_and_the_optimizer_kept(generator):
    """The paper's code's model reset (``last:1+head``, ``init=torch_default``, ``optimizer=keep``): exactly the
    last hidden layer and the head change, drawn from U(±1/sqrt(fan_in)) (biases too, which the model's own
    truncated-normal init sets to zero), and the optimizer state is not touched."""
    model = perturbed(Dynamics())
    opt = torch.optim.Adam(model.parameters())
    model.net(torch.randn(M, 4, IN)).sum().backward()
    opt.step()
    moments = {p: {k: v.clone() for k, v in st.items()} for p, st in opt.state.items()}
    before = snapshot(model)
    spec = ResetSpec("last:1+head", init="torch_default", optimizer="keep")
    report = reset_(model, spec, generator=generator, optimizer=opt)
    assert changed(before, model) == {"net.hidden.3.weight", "net.hidden.3.bias", "net.head.weight", "net.head.bias"}
    assert report.layers == ("net.hidden.3", "net.head")
    for layer in (model.net.hidden[3], model.net.head):
        bound = 1 / math.sqrt(layer.in_features)
        for p in (layer.weight, layer.bias):
            assert p.abs().max() <= bound and p.abs().max() > 0.8 * bound  # uniform over the whole range
    assert opt.state.keys() == moments.keys()
    assert all(torch.equal(v, moments[p][k]) for p, st in opt.state.items() for k, v in st.items())
    own = perturbed(Dynamics())
    reset_(own, ResetSpec("last:1+head"), generator=generator)
    assert not own.net.head.bias.any()  # the model's own init: zero biases
    with pytest.raises(ValueError, match="init must be"):
        ResetSpec("last:1", init="xavier")
