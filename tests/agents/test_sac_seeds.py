"""SAC's seed axis (issue 12): S agents of one config stacked on a leading axis learn as S agents of their own."""

import pytest
import torch

from primacy.agents import sac as sac_module
from primacy.agents.sac import SAC, SACConfig

CFG = SACConfig(hidden=[32, 32], batch_size=16)
OBS, A, B, S = 5, 2, 16, 3


def _batch(gen: torch.Generator, lead: tuple[int, ...]) -> dict[str, torch.Tensor]:
    return {"obs": torch.randn(*lead, B, OBS, generator=gen), "act": torch.rand(*lead, B, A, generator=gen) * 2 - 1,
            "rew": torch.randn(*lead, B, generator=gen), "next_obs": torch.randn(*lead, B, OBS, generator=gen),
            "done": (torch.rand(*lead, B, generator=gen) < 0.2).float()}


def _stack_into(stacked: SAC, singles: list[SAC]) -> None:
    """Give seed s of ``stacked`` the parameters of ``singles[s]`` (actor member s; critic members 2s, 2s+1)."""
    with torch.no_grad():
        for net in ("actor", "critic", "critic_target"):
            for name, p in getattr(stacked, net).named_parameters():
                p.copy_(torch.cat([dict(getattr(a, net).named_parameters())[name] for a in singles]))
        stacked.log_alpha.copy_(torch.cat([a.log_alpha for a in singles]))  # each single's is [1]


def _singles(n: int = S) -> list[SAC]:
    return [SAC(OBS, A, CFG, target_entropy=-2.0) for _ in range(n)]


def test_each_seed_of_a_stacked_sac_learns_as_its_own_agent(monkeypatch):
    torch.manual_seed(0)
    singles = _singles()
    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    _stack_into(stacked, singles)
    # the policy noise is drawn per call, in a different order for S agents than for one stacked one: use the mean
    policy = sac_module.squashed_gaussian
    monkeypatch.setattr(sac_module, "squashed_gaussian", lambda out, deterministic=False, noise=None, generator=None:
                        policy(out, deterministic, torch.zeros(*out.shape[:-1], out.shape[-1] // 2)))
    gen = torch.Generator().manual_seed(1)
    for _ in range(5):
        batch = _batch(gen, (S,))
        out = stacked.update(batch)
        outs = [a.update({k: v[s: s + 1] for k, v in batch.items()}) for s, a in enumerate(singles)]
        for key, value in out.items():
            assert value.shape == (S,), key
            assert all(o[key].shape == (1,) for o in outs), key
            torch.testing.assert_close(value, torch.cat([o[key] for o in outs]), rtol=1e-5, atol=1e-6)
    for s, agent in enumerate(singles):
        for net in ("actor", "critic", "critic_target"):
            mine = dict(getattr(stacked, net).named_parameters())
            for name, p in getattr(agent, net).named_parameters():
                k = 1 if net == "actor" else 2
                torch.testing.assert_close(mine[name][k * s: k * (s + 1)], p, rtol=1e-5, atol=1e-6)
        torch.testing.assert_close(stacked.log_alpha[s: s + 1], agent.log_alpha, rtol=1e-5, atol=1e-6)
    obs, act = torch.randn(S, 7, OBS), torch.rand(S, 7, A) * 2 - 1
    torch.testing.assert_close(stacked.act(obs, deterministic=True),
                               torch.stack([a.act(obs[s], deterministic=True, seed=0) for s, a in enumerate(singles)]))
    assert stacked.act(obs[:, 0]).shape == (S, A) and stacked.min_q(obs, act).shape == (S, 7)
    q = stacked.q_value(obs, act)
    assert q.shape == (S, 2, 7)
    for s, agent in enumerate(singles):  # one seed's acting and critics: `seed=s` picks its members only
        torch.testing.assert_close(stacked.act(obs[s], deterministic=True, seed=s),
                                   agent.act(obs[s], deterministic=True, seed=0))
        torch.testing.assert_close(stacked.act(obs[s, 0], deterministic=True, seed=s),
                                   agent.act(obs[s, 0], deterministic=True, seed=0))
        torch.testing.assert_close(stacked.q_value(obs[s], act[s], seed=s), q[s])
        torch.testing.assert_close(stacked.q_value(obs[s], act[s], seed=s), agent.q_value(obs[s], act[s], seed=0),
                                   rtol=1e-5, atol=1e-5)
        torch.testing.assert_close(stacked.min_q(obs[s], act[s], seed=s), q[s].amin(0))


def test_updates_are_n_update_steps_on_the_batches_in_order():
    torch.manual_seed(0)
    a = SAC(OBS, A, CFG, -2.0, seeds=S)
    b = SAC(OBS, A, CFG, -2.0, seeds=S)
    b.load_state_dict(a.state_dict())
    gen = torch.Generator().manual_seed(6)
    steps = [_batch(gen, (S,)) for _ in range(3)]
    torch.manual_seed(7)
    last = a.updates({k: torch.stack([st[k] for st in steps]) for k in steps[0]})  # [n, S, B, ...]
    torch.manual_seed(7)
    outs = [b.update(st) for st in steps]
    for k, v in last.items():
        assert v.shape == (S,) and torch.equal(v, outs[-1][k]), k
    for p, q in zip(a.actor.parameters(), b.actor.parameters(), strict=True):
        assert torch.equal(p, q)
    for p, q in zip(a.critic_target.parameters(), b.critic_target.parameters(), strict=True):
        assert torch.equal(p, q)


def test_seeds_do_not_leak_into_each_other():
    """A batch change in one seed moves only that seed's parameters."""
    torch.manual_seed(0)
    a, b = SAC(OBS, A, CFG, -2.0, seeds=S), SAC(OBS, A, CFG, -2.0, seeds=S)
    b.load_state_dict(a.state_dict())
    batch = _batch(torch.Generator().manual_seed(2), (S,))
    other = {k: v.clone() for k, v in batch.items()}
    other["rew"][1] += 10.0  # seed 1 only: its critics move, and through them its actor
    torch.manual_seed(3)
    a.update(batch)
    torch.manual_seed(3)
    b.update(other)
    for net, k in (("actor", 1), ("critic", 2)):
        moved = torch.zeros(S * k, dtype=torch.bool)
        for p, q in zip(getattr(a, net).parameters(), getattr(b, net).parameters(), strict=True):
            moved |= (p - q).flatten(1).abs().amax(1) > 0  # per member
        assert moved.view(S, k).all(1).tolist() == [False, True, False], net  # seeds 0 and 2 bit-equal
    assert (a.log_alpha == b.log_alpha).tolist() == [True, True, True]  # alpha's step used the same log-probs


def test_seed_states_are_single_agent_states_and_load_back_exactly(assert_same_state):
    """Each seed checkpoints as a one-agent SAC (its own run dir's format); loading them back is exact."""
    torch.manual_seed(0)
    singles = _singles()
    gen = torch.Generator().manual_seed(4)
    for agent in singles:
        for _ in range(3):
            agent.update(_batch(gen, (1,)))
    # the single-run checkpoint format: log_alpha 0-dim, an actor of one member, twin critics
    one = singles[0].seed_state(0)
    assert one.keys() == singles[0].state_dict().keys()
    assert one["log_alpha"].shape == () and one["alpha_optim"]["state"][0]["exp_avg"].shape == ()
    assert one["actor"]["head.weight"].shape[0] == 1 and one["actor_optim"]["state"][0]["exp_avg"].shape[0] == 1
    for net in ("critic", "critic_target"):
        assert one[net]["head.weight"].shape[0] == 2, net
    assert one["critic_optim"]["state"][0]["exp_avg"].shape[0] == 2
    clone = SAC(OBS, A, CFG, target_entropy=-2.0)
    clone.load_seed_states([one])  # what a single run restores from its checkpoint
    assert_same_state(clone.state_dict(), singles[0].state_dict())

    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    stacked.load_seed_states([a.seed_state(0) for a in singles])
    state = stacked.state_dict()
    for s, agent in enumerate(singles):
        assert_same_state(stacked.seed_state(s), agent.seed_state(0), f"seed {s}")
        assert_same_state(stacked.seed_state(s, state), agent.seed_state(0), f"seed {s} of a saved state")
    # the stacked agent updates on from the singles' optimizer moments: one more step, as three agents would
    torch.manual_seed(5)
    batch = _batch(gen, (S,))
    stacked.update(batch)
    assert all(int(st["step"]) == 4 for st in stacked.actor_optim.state_dict()["state"].values())
    assert stacked.actor_optim.state_dict()["state"][0]["exp_avg"].shape[0] == S
    again = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    again.load_seed_states([stacked.seed_state(s) for s in range(S)])
    assert_same_state(again.state_dict(), stacked.state_dict())
    with pytest.raises(ValueError, match=f"2 seed states for an agent of {S} seeds"):
        again.load_seed_states([stacked.seed_state(s) for s in range(2)])


def test_seeds_that_took_different_numbers_of_steps_do_not_stack():
    torch.manual_seed(0)
    a, b = _singles(2)
    stacked = SAC(OBS, A, CFG, -2.0, seeds=2)
    gen = torch.Generator().manual_seed(4)
    a.update(_batch(gen, (1,)))
    with pytest.raises(ValueError, match="different parameters"):
        stacked.load_seed_states([a.seed_state(0), b.seed_state(0)])  # b has no optimizer state yet
    b.update(_batch(gen, (1,)))
    a.update(_batch(gen, (1,)))
    with pytest.raises(ValueError, match="numbers of steps"):
        stacked.load_seed_states([a.seed_state(0), b.seed_state(0)])


def test_each_seed_resets_as_its_own_agent_with_its_own_generator(assert_same_state):
    torch.manual_seed(0)
    singles = _singles()
    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    gen = torch.Generator().manual_seed(8)
    stacked.update(_batch(gen, (S,)))
    for a in singles:
        a.update(_batch(gen, (1,)))
    stacked.reset_agent([torch.Generator().manual_seed(10 + s) for s in range(S)])
    for s, a in enumerate(singles):
        a.reset_agent([torch.Generator().manual_seed(10 + s)])
        assert_same_state(stacked.seed_state(s), a.seed_state(0), f"seed {s}")  # weights, alpha, empty optimizers
    for opt in (stacked.actor_optim, stacked.critic_optim, stacked.alpha_optim):
        assert len(opt.state) == 0
    weights = stacked.actor.head.weight
    assert not torch.equal(weights[0], weights[1])  # each seed drew its own


def test_init_seed_draws_a_seed_as_a_one_seed_agent_built_now(assert_same_state):
    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    for s in range(S):
        torch.manual_seed(100 + s)
        stacked.init_seed(s)
    for s in range(S):
        torch.manual_seed(100 + s)
        one = SAC(OBS, A, CFG, target_entropy=-2.0)
        mine = stacked.seed_state(s)
        for net in ("actor", "critic", "critic_target"):
            assert_same_state(mine[net], getattr(one, net).state_dict(), f"seed {s} {net}")
        assert_same_state(stacked.actor_state(s), one.actor.state_dict(), f"seed {s} actor_state")
    g = torch.Generator().manual_seed(3)
    stacked.init_seed(1, g)
    one = SAC(OBS, A, CFG, target_entropy=-2.0)
    one.init_seed(0, torch.Generator().manual_seed(3))
    assert_same_state(stacked.seed_state(1)["critic"], one.critic.state_dict())
    assert_same_state(stacked.seed_state(1)["critic_target"], one.critic.state_dict())  # targets copy the critics


def test_seed_count_is_checked():
    for bad in (0, -1):
        with pytest.raises(ValueError, match="seeds"):
            SAC(OBS, A, CFG, -2.0, seeds=bad)
