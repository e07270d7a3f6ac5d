"""SAC with a seed axis (issue 12): S agents of one config stacked on a leading axis learn as S agents of their own."""

import pytest
import torch

from primacy.agents.sac import SAC, SACConfig
from primacy.agents.seed_states import seed_state, stacked_state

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
        stacked.log_alpha.copy_(torch.stack([a.log_alpha for a in singles]))


def test_each_seed_of_a_stacked_sac_learns_as_its_own_agent(monkeypatch):
    torch.manual_seed(0)
    singles = [SAC(OBS, A, CFG, target_entropy=-2.0) for _ in range(S)]
    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    _stack_into(stacked, singles)
    # the policy noise is drawn per call, in a different order for S agents than for one stacked one: use the mean
    monkeypatch.setattr(torch, "randn_like", torch.zeros_like)
    gen = torch.Generator().manual_seed(1)
    for _ in range(5):
        batch = _batch(gen, (S,))
        out = stacked.update(batch)
        outs = [a.update({k: v[s] for k, v in batch.items()}) for s, a in enumerate(singles)]
        for key, value in out.items():
            assert value.shape == (S,), key
            torch.testing.assert_close(value, torch.stack([o[key] for o in outs]), rtol=1e-5, atol=1e-6)
    for s, agent in enumerate(singles):
        for net in ("actor", "critic", "critic_target"):
            mine = dict(getattr(stacked, net).named_parameters())
            for name, p in getattr(agent, net).named_parameters():
                k = 1 if net == "actor" else 2
                torch.testing.assert_close(mine[name][k * s: k * (s + 1)], p, rtol=1e-5, atol=1e-6)
    obs = torch.randn(S, 7, OBS)
    torch.testing.assert_close(stacked.act(obs, deterministic=True),
                               torch.stack([a.act(obs[s], deterministic=True) for s, a in enumerate(singles)]))
    assert stacked.act(obs[:, 0]).shape == (S, A) and stacked.min_q(obs, torch.zeros(S, 7, A)).shape == (S, 7)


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


def test_seed_states_are_single_agent_states_and_stack_back_exactly(assert_same_state):
    """Each seed checkpoints as a one-agent SAC (its own run dir's format); stacking them back is exact."""
    torch.manual_seed(0)
    singles = [SAC(OBS, A, CFG, target_entropy=-2.0) for _ in range(S)]
    gen = torch.Generator().manual_seed(4)
    for agent in singles:
        for _ in range(3):
            agent.update(_batch(gen, ()))
    stacked = SAC(OBS, A, CFG, target_entropy=-2.0, seeds=S)
    stacked.load_state_dict(stacked_state([a.state_dict() for a in singles]))
    state = stacked.state_dict()
    for s, agent in enumerate(singles):
        assert_same_state(seed_state(state, s), agent.state_dict(), f"seed {s}")
    # the stacked agent updates on from the singles' optimizer moments: one more step, as three agents would
    torch.manual_seed(5)
    batch = _batch(gen, (S,))
    stacked.update(batch)
    assert all(int(st["step"]) == 4 for st in stacked.actor_optim.state_dict()["state"].values())
    assert stacked.actor_optim.state_dict()["state"][0]["exp_avg"].shape[0] == S
    again = stacked_state([seed_state(stacked.state_dict(), s) for s in range(S)])
    assert_same_state(again, stacked.state_dict())


def test_seeds_that_took_different_numbers_of_steps_do_not_stack():
    torch.manual_seed(0)
    a, b = SAC(OBS, A, CFG, -2.0), SAC(OBS, A, CFG, -2.0)
    gen = torch.Generator().manual_seed(4)
    a.update(_batch(gen, ()))
    with pytest.raises(ValueError, match="different parameters"):
        stacked_state([a.state_dict(), b.state_dict()])  # b has no optimizer state yet
    b.update(_batch(gen, ()))
    a.update(_batch(gen, ()))
    with pytest.raises(ValueError, match="numbers of steps"):
        stacked_state([a.state_dict(), b.state_dict()])


def test_seed_count_is_checked():
    with pytest.raises(ValueError, match="seeds"):
        SAC(OBS, A, CFG, -2.0, seeds=-1)
