import copy
import dataclasses
import io
import math

import pytest
import torch
from torch import nn
from torch.distributions import Normal, TanhTransform, TransformedDistribution

from primacy.agents.sac import SAC, SACConfig, tanh_gaussian_log_prob

OBS, ACT, B = 5, 2, 32


def make_agent(seed: int = 0, **cfg) -> SAC:
    """An fp32 agent: these tests check the math against fp32 references (bf16: tests/nn/test_precision.py)."""
    torch.manual_seed(seed)
    return SAC(OBS, ACT, SACConfig(**{"hidden": [32, 32], "precision": "fp32", **cfg}), target_entropy=-float(ACT))


def make_batch(seed: int = 0, n: int = B) -> dict[str, torch.Tensor]:
    """A batch of the one-seed agent: ``[1, n, ...]`` (the seed axis of a single run)."""
    g = torch.Generator().manual_seed(seed)
    return {
        "obs": torch.randn(1, n, OBS, generator=g),
        "act": torch.rand(1, n, ACT, generator=g) * 2 - 1,
        "rew": torch.randn(1, n, generator=g),
        "next_obs": torch.randn(1, n, OBS, generator=g),
        "done": torch.rand(1, n, generator=g) < 0.3,
    }


def params(agent: SAC) -> list[torch.Tensor]:
    nets = (agent.actor, agent.critic, agent.critic_target)
    return [p.detach().clone() for net in nets for p in net.parameters()] + [agent.log_alpha.detach().clone()]


def test_fused_critics_equal_two_separate_mlps():
    agent = make_agent()
    obs, act = torch.randn(7, OBS), torch.rand(7, ACT) * 2 - 1
    batched = agent.q_value(obs[None], act[None])  # [S=1, 2, B]
    assert batched.shape == (1, 2, 7)
    fused = agent.q_value(obs, act, seed=0)  # one seed's twins, [2, B]
    assert fused.shape == (2, 7)
    torch.testing.assert_close(batched[0], fused)
    layers = [*agent.critic.hidden, agent.critic.head]
    for m in range(2):
        mods: list[nn.Module] = []
        for i, layer in enumerate(layers):
            lin = nn.Linear(layer.in_features, layer.out_features)
            with torch.no_grad():
                lin.weight.copy_(layer.weight[m].T)
                lin.bias.copy_(layer.bias[m, 0])
            mods += [lin] if i == len(layers) - 1 else [lin, nn.ReLU()]
        separate = nn.Sequential(*mods)(torch.cat([obs, act], -1)).squeeze(-1)
        torch.testing.assert_close(fused[m], separate.detach())
    assert not torch.allclose(fused[0], fused[1])
    torch.testing.assert_close(agent.min_q(obs, act, seed=0), fused.amin(0))
    torch.testing.assert_close(agent.min_q(obs[None], act[None]), fused.amin(0)[None])


def test_tanh_gaussian_log_prob_matches_torch_distributions():
    mean = torch.tensor([[0.3, -1.0], [1.5, 0.0], [-0.2, 0.7]], dtype=torch.float64)
    log_std = torch.tensor([[-0.5, 0.2], [-1.0, 0.0], [0.4, -2.0]], dtype=torch.float64)
    eps = torch.tensor([[0.1, -0.7], [1.2, 0.3], [-0.4, 2.0]], dtype=torch.float64)
    u = mean + log_std.exp() * eps
    dist = TransformedDistribution(Normal(mean, log_std.exp()), [TanhTransform()])
    expected = dist.log_prob(torch.tanh(u)).sum(-1)
    torch.testing.assert_close(tanh_gaussian_log_prob(eps, log_std, u), expected)
    # The stable form stays finite and exact where tanh(u) rounds to 1 in float32.
    big = torch.tensor([[12.0]])
    exact = -0.5 * math.log(2 * math.pi) + 2 * math.log(math.cosh(12.0))  # log(1 - tanh²) = -2 log cosh
    val = tanh_gaussian_log_prob(torch.zeros(1, 1), torch.zeros(1, 1), big)
    assert torch.isfinite(val).all()
    assert val.item() == pytest.approx(exact, rel=1e-5)


def test_policy_sample_log_prob_is_its_density():
    agent = make_agent()
    obs = torch.randn(6, OBS)
    torch.manual_seed(3)
    action, logp = agent._policy(obs[None])
    assert action.shape == (1, 6, ACT) and logp.shape == (1, 6)
    action, logp = action[0], logp[0]
    torch.manual_seed(3)
    mean, log_std = agent.actor(obs).squeeze(0).detach().chunk(2, -1)
    eps = torch.randn_like(mean)
    std = log_std.clamp(-20, 2).exp()
    dist = TransformedDistribution(Normal(mean.double(), std.double()), [TanhTransform(cache_size=1)])
    u = (mean + std * eps).double()
    y = dist.transforms[0](u)
    torch.testing.assert_close(action.detach().double(), y)
    torch.testing.assert_close(logp.detach().double(), dist.log_prob(y).sum(-1), rtol=1e-4, atol=1e-4)
    assert action.abs().max() <= 1
    torch.testing.assert_close(agent.act(obs[None], deterministic=True), torch.tanh(mean)[None])  # [S, B, a]
    torch.testing.assert_close(agent.act(obs, deterministic=True, seed=0), torch.tanh(mean))  # one seed's [B, a]
    torch.testing.assert_close(agent.act(obs[:1], deterministic=True), torch.tanh(mean[:1]))  # [S, o] -> [S, a]
    assert agent.act(obs[0], seed=0).shape == (ACT,)
    assert agent.act(obs[:1]).shape == (1, ACT)


def test_log_std_is_clamped():
    agent = make_agent()
    with torch.no_grad():
        agent.actor.head.bias[0, 0, ACT:] = torch.tensor([50.0, -50.0])  # log-std far out of range
        agent.actor.head.weight[0, :, ACT:] = 0.0
    torch.manual_seed(0)
    _, logp = agent._policy(torch.zeros(1, 1, OBS))
    torch.manual_seed(0)
    eps = torch.randn(1, ACT)
    mean = agent.actor(torch.zeros(1, OBS))[0, :, :ACT].detach()
    log_std = torch.tensor([[2.0, -20.0]])
    torch.testing.assert_close(logp[0].detach(), tanh_gaussian_log_prob(eps, log_std, mean + log_std.exp() * eps))


def test_critic_loss_uses_clipped_double_q_soft_target_masked_by_done():
    agent = make_agent()
    agent.update(make_batch(1))  # targets and critics differ, alpha != 1
    batch = make_batch(2)
    done = batch["done"].float()
    q = agent.q_value(batch["obs"], batch["act"])[0]  # the one seed's twins, [2, B]
    torch.manual_seed(4)
    next_act, next_logp = agent._policy(batch["next_obs"])
    q_next = agent.critic_target(torch.cat([batch["next_obs"][0], next_act[0]], -1)).squeeze(-1)
    soft_v = torch.minimum(q_next[0], q_next[1]) - agent.alpha * next_logp[0]
    target = (batch["rew"][0] + agent.cfg.gamma * (1 - done[0]) * soft_v).detach()
    expected = 0.5 * ((q[0] - target) ** 2).mean() + 0.5 * ((q[1] - target) ** 2).mean()
    torch.manual_seed(4)
    out = agent.update(batch)
    assert all(v.shape == (1,) for v in out.values())  # one value per seed
    torch.testing.assert_close(out["critic_loss"], expected.reshape(1))
    torch.testing.assert_close(out["q_mean"], q.mean().reshape(1))


def test_polyak_update_and_targets_get_no_gradient():
    agent = make_agent(tau=0.1)
    with torch.no_grad():
        for p in agent.critic.parameters():
            p.add_(torch.randn_like(p))
    old = [p.clone().double() for p in agent.critic_target.parameters()]
    agent.update_target()
    for o, new, t in zip(old, agent.critic.parameters(), agent.critic_target.parameters(), strict=True):
        torch.testing.assert_close(t.double(), 0.9 * o + 0.1 * new.double(), rtol=1e-6, atol=1e-6)
    # Inside update the targets move only by the Polyak step: no gradient, no optimizer.
    old = [p.clone().double() for p in agent.critic_target.parameters()]
    agent.update(make_batch())
    for o, new, t in zip(old, agent.critic.parameters(), agent.critic_target.parameters(), strict=True):
        assert t.grad is None and not t.requires_grad
        torch.testing.assert_close(t.double(), 0.9 * o + 0.1 * new.double(), rtol=1e-6, atol=1e-6)
    assert all(p.requires_grad for p in agent.critic.parameters())


@pytest.mark.parametrize(("target_entropy", "sign"), [(-10.0, -1), (10.0, 1)])
def test_alpha_moves_towards_target_entropy(target_entropy: float, sign: int):
    agent = make_agent()
    agent.target_entropy = target_entropy  # entropy above (-10) or below (+10) the target
    before = agent.alpha.item()
    for i in range(3):
        out = agent.update(make_batch(i))
    assert sign * (agent.alpha.item() - before) > 0
    assert out["alpha"].item() != before


def test_learns_one_step_bandit():
    torch.manual_seed(0)
    agent = SAC(1, 1, SACConfig(hidden=[64, 64], lr=3e-3, init_alpha=0.1), target_entropy=-1.0)
    obs = torch.zeros(1, 128, 1)
    for _ in range(300):
        act = torch.rand(1, 128, 1) * 2 - 1
        batch = {"obs": obs, "act": act, "rew": -((act[..., 0] - 0.5) ** 2), "next_obs": obs,
                 "done": torch.ones(1, 128)}
        out = agent.update(batch)
    assert agent.act(obs[:, 0], deterministic=True).item() == pytest.approx(0.5, abs=0.05)
    assert out["critic_loss"].item() < 0.01


def test_reset_agent_is_full_and_reproducible():
    agent = make_agent()
    for i in range(3):
        agent.update(make_batch(i))
    before = params(agent)
    agent.reset_agent([torch.Generator().manual_seed(1)])
    after = params(agent)
    for old, new in zip(before, after, strict=True):
        assert not torch.equal(old, new)
    assert agent.log_alpha.item() == pytest.approx(math.log(agent.cfg.init_alpha))
    for a, b in zip(agent.critic.parameters(), agent.critic_target.parameters(), strict=True):
        assert torch.equal(a, b)
    for opt in (agent.actor_optim, agent.critic_optim, agent.alpha_optim):
        assert len(opt.state) == 0
    other = make_agent(seed=7)
    other.update(make_batch(9))
    other.reset_agent([torch.Generator().manual_seed(1)])
    for a, b in zip(after, params(other), strict=True):
        assert torch.equal(a, b)
    agent.update(make_batch())  # the fresh optimizers drive the fresh parameters
    assert not torch.equal(params(agent)[0], after[0])


def test_state_dict_round_trip_continues_bit_identically():
    agent = make_agent()
    for i in range(3):
        agent.update(make_batch(i))
    buf = io.BytesIO()
    torch.save(agent.state_dict(), buf)
    buf.seek(0)
    clone = make_agent(seed=5)
    clone.load_state_dict(torch.load(buf, weights_only=True))
    outs = []
    for a in (agent, clone):
        torch.manual_seed(11)
        outs.append([a.update(make_batch(i)) for i in range(2)])
    for left, right in zip(*outs, strict=True):
        for k in left:
            assert torch.equal(left[k], right[k]), k
    for p, q in zip(params(agent), params(clone), strict=True):
        assert torch.equal(p, q)
    with pytest.raises(KeyError, match="critic_optim"):
        clone.load_state_dict({k: v for k, v in agent.state_dict().items() if k != "critic_optim"})


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_runs_on_cuda():
    torch.manual_seed(0)
    agent = SAC(OBS, ACT, SACConfig(hidden=[32, 32]), target_entropy=-float(ACT), device="cuda")
    batch = {k: v.cuda() for k, v in make_batch().items()}
    out = agent.update(batch)
    assert all(v.device.type == "cuda" for v in out.values())
    assert agent.act(batch["obs"]).device.type == "cuda"
    agent.reset_agent([torch.Generator().manual_seed(0)])
    clone = SAC(OBS, ACT, SACConfig(hidden=[32, 32]), target_entropy=-float(ACT), device="cuda")
    clone.load_state_dict(agent.state_dict())
    torch.manual_seed(1)
    a = agent.update(batch)
    torch.manual_seed(1)
    b = clone.update(batch)
    assert all(torch.equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("case", ["relu", "silu", "clamped log-std", "tied twins"])
def test_fused_update_equals_the_autograd_update(case: str):
    """Three updates of a 2-seed agent with fused networks (the first creates Adam's state, the later ones take
    the fused Adam path) end where ``backprop=autograd`` (the modules' own forward under autograd, the same
    losses) ends: actor, critics, targets and temperature."""
    torch.manual_seed(0)
    cfg = SACConfig(hidden=[16, 16], precision="fp32", act="silu" if case == "silu" else "relu")
    agent = SAC(OBS, ACT, cfg, target_entropy=-float(ACT), seeds=2)
    with torch.no_grad():
        if case == "clamped log-std":  # some rows' log-std beyond the clamp: no gradient there
            agent.actor.head.bias[:, :, ACT:] = torch.tensor([2.5, -1.0])
        if case == "tied twins":  # equal twins: min's gradient splits between them
            for p in agent.critic.parameters():
                p[1::2] = p[0::2]
            agent.critic_target.load_state_dict(agent.critic.state_dict())
    ref = SAC(OBS, ACT, dataclasses.replace(cfg, backprop="autograd"), target_entropy=-float(ACT), seeds=2)
    ref.load_state_dict(agent.state_dict())
    start = params(agent)
    for step in range(3):
        g = torch.Generator().manual_seed(step)
        batch = {"obs": torch.randn(2, B, OBS, generator=g), "act": torch.rand(2, B, ACT, generator=g) * 2 - 1,
                 "rew": torch.randn(2, B, generator=g), "next_obs": torch.randn(2, B, OBS, generator=g),
                 "done": torch.rand(2, B, generator=g) < 0.3}
        outs = []
        for a in (agent, ref):
            torch.manual_seed(10 + step)
            outs.append(a.update(batch))
        for k in outs[0]:
            torch.testing.assert_close(outs[0][k], outs[1][k], rtol=1e-5, atol=1e-6)
    for mine, theirs in zip(params(agent), params(ref), strict=True):
        torch.testing.assert_close(mine, theirs, rtol=1e-5, atol=1e-6)
    assert all(not torch.equal(p, p0) for p, p0 in zip(params(agent), start, strict=True))  # every tensor moved


class _BehaviourCloned(SAC):
    """A researcher's change: a behaviour-cloning term added to the actor loss."""

    def actor_loss(self, obs, action, logp, alpha):
        return super().actor_loss(obs, action, logp, alpha) + 10.0 * action.square().mean((-2, -1))


class _HuberCritic(SAC):
    """A researcher's change: a Huber critic loss in place of the squared error."""

    def critic_loss(self, batch, next_act, next_logp, alpha):
        _, q = super().critic_loss(batch, next_act, next_logp, alpha)
        target = self.td_target(batch, next_act, next_logp, alpha).unsqueeze(-2).expand_as(q)
        return torch.nn.functional.huber_loss(q, target, reduction="none", delta=0.1).mean(-1).sum(-1), q


@pytest.mark.parametrize("backprop", ["fused", "autograd"])
@pytest.mark.parametrize(("changed", "moved"), [(_BehaviourCloned, "actor"), (_HuberCritic, "critic")])
def test_a_loss_changed_in_a_subclass_changes_training(changed, moved: str, backprop: str):
    """The loss that is logged is the loss that is differentiated: a term added in a subclass trains the
    networks differently (and the other network not at all before the next update)."""
    trained = []
    for cls in (SAC, changed):
        torch.manual_seed(0)
        agent = cls(OBS, ACT, SACConfig(hidden=[16, 16], precision="fp32", backprop=backprop), target_entropy=-2.0)
        torch.manual_seed(1)
        agent.update(make_batch())
        trained.append(agent)
    base, other = (dict(a.__getattribute__(moved).named_parameters()) for a in trained)
    assert any(not torch.equal(base[k], other[k]) for k in base)
    if moved == "critic":  # the first update's actor step runs after the critic step: it moves too
        return
    for p, q in zip(trained[0].critic.parameters(), trained[1].critic.parameters(), strict=True):
        assert torch.equal(p, q)


def test_a_network_the_fused_path_cannot_differentiate_is_refused_at_build(monkeypatch):
    from primacy.agents import sac as sac_module
    from primacy.nn.backprop import UnfusableNetwork
    from primacy.nn.ensemble import EnsembleMLP

    class Normed(EnsembleMLP):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.norm = nn.LayerNorm(self.head.in_features)

        def features(self, x, members=None):
            return self.norm(super().features(x, members))

    monkeypatch.setattr(sac_module, "EnsembleMLP", Normed)
    with pytest.raises(UnfusableNetwork, match=r"^agent\.actor: Normed overrides features\(\)"):
        make_agent()
    agent = make_agent(backprop="autograd")  # the module's own forward: the norm is trained
    before = agent.actor.norm.weight.detach().clone()
    agent.update(make_batch())
    assert not torch.equal(agent.actor.norm.weight, before)


def test_the_agent_reset_of_the_papers_code_redraws_the_networks_and_keeps_temperature_and_optimizers():
    """``AgentReset.networks``: actor, critics and targets re-drawn (the targets their own draws, not copies of
    the critics), ``log_alpha`` and every optimizer state kept; ``all`` resets those too."""
    from primacy.agents.sac import AgentReset

    cfg = SACConfig(hidden=[16, 16], precision="fp32")
    kept = SAC(OBS, ACT, cfg, target_entropy=-float(ACT))
    for i in range(3):
        kept.update(make_batch(i))
    full = copy.deepcopy(kept)
    alpha, actor = kept.log_alpha.clone(), [p.clone() for p in kept.actor.parameters()]
    steps = [st["step"].clone() for st in kept.critic_optim.state.values()]
    kept.reset_agent([torch.Generator().manual_seed(1)], AgentReset.networks)
    assert torch.equal(kept.log_alpha, alpha) and [st["step"] for st in kept.critic_optim.state.values()] == steps
    assert all(not torch.equal(p, q) for p, q in zip(kept.actor.parameters(), actor, strict=True))
    assert not any(torch.equal(t, c) for t, c in zip(kept._target_params, kept._critic_params, strict=True))
    full.reset_agent([torch.Generator().manual_seed(1)], AgentReset.all)
    assert not full.critic_optim.state and all(torch.equal(t, c) for t, c in
                                               zip(full._target_params, full._critic_params, strict=True))
    assert all(torch.equal(p, q) for p, q in zip(kept.critic.parameters(), full.critic.parameters(), strict=True))
