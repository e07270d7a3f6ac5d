"""MMSE and VME (Appendix A) against hand computations on models with known outputs."""

import math

import torch

from primacy.metrics.model_error import mmse, model_errors, sample_members, vme


class _KnownModel:
    """M members per seed; seed s's member i predicts Δobs = (i + 1) · 0.1 + s in every dim, reward 0,
    fixed log-variance."""

    def __init__(self, members: int, obs_dim: int, logvar: float):
        self.members, self.obs_dim, self.logvar = members, obs_dim, logvar

    def __call__(self, obs, act, seed):
        n = obs.shape[0]
        shift = 0.1 * torch.arange(1, self.members + 1, dtype=torch.float32).view(-1, 1, 1) + seed
        mean = torch.cat([torch.zeros(self.members, n, 1), shift.expand(self.members, n, self.obs_dim)], -1)
        return mean, torch.full_like(mean, self.logvar)


def test_mmse_matches_hand_computation_deterministic():
    obs = torch.zeros(4, 2)
    model = _KnownModel(members=2, obs_dim=2, logvar=-80.0)  # variance ~ 0: no sampling noise
    pred = sample_members(model, obs, torch.zeros(4, 1), torch.Generator().manual_seed(0))
    next_obs = torch.full((4, 2), 0.1)  # member 0 is exact, member 1 is off by 0.1 in both dims
    # member 0: 0; member 1: 2 * 0.1^2 = 0.02; mean over members = 0.01
    assert math.isclose(float(mmse(pred, next_obs)), 0.01, rel_tol=1e-5)
    # seed 1's members (shifted by 1): member 0 off by 1, member 1 by 1.1, in both dims
    pred = sample_members(model, obs, torch.zeros(4, 1), torch.Generator().manual_seed(0), seed=1)
    assert pred.shape == (2, 4, 2)
    assert math.isclose(float(mmse(pred, next_obs)), (2 * 1.0**2 + 2 * 1.1**2) / 2, rel_tol=1e-5)


def test_mmse_includes_the_sampling_variance():
    obs = torch.zeros(20_000, 3)
    model = _KnownModel(members=1, obs_dim=3, logvar=math.log(0.04))
    pred = sample_members(model, obs, torch.zeros(20_000, 1), torch.Generator().manual_seed(1))
    # E||s' - ŝ'||² = ||bias||² + D·σ² = 0 + 3 · 0.04 when s' equals the member's mean
    assert math.isclose(float(mmse(pred, torch.full((20_000, 3), 0.1))), 0.12, rel_tol=0.03)


def test_vme_matches_hand_computation():
    pred = torch.tensor([[[1.0, 2.0]], [[0.0, 0.0]]])  # M=2, N=1, D=2
    next_obs = torch.tensor([[1.0, 1.0]])

    def value(s):  # V(s) = 2 · (s0 + s1)
        return 2 * s.sum(-1)

    # V(s') = 4; member 0: V = 6 → 4, member 1: V = 0 → 16; mean = 10
    assert math.isclose(float(vme(pred, next_obs, value)), 10.0)


def test_model_errors_uses_min_critic_of_deterministic_policy():
    class _Agent:
        """Seed s's critic: V(s') = (s + 1) · Σ s'."""

        def __init__(self):
            self.seeds = []

        def act(self, obs, deterministic=False, seed=None):
            assert deterministic
            self.seeds.append(seed)
            return torch.zeros(obs.shape[0], 1)

        def min_q(self, obs, act, seed=None):
            self.seeds.append(seed)
            return (seed + 1) * obs.sum(-1)

    batch = {"obs": torch.zeros(3, 2), "act": torch.zeros(3, 1), "next_obs": torch.full((3, 2), 0.1)}
    agent = _Agent()
    out = model_errors(_KnownModel(2, 2, -80.0), agent, batch, torch.Generator().manual_seed(0))
    assert math.isclose(out["mmse"], 0.01, rel_tol=1e-5)
    assert math.isclose(out["vme"], 0.5 * (0.2**2), rel_tol=1e-4)  # member 1: V off by 0.2
    assert set(agent.seeds) == {0}  # the default seed is 0
    # seed 1: its own members (off by 1 and 1.1 per dim) and its own critic and policy
    agent = _Agent()
    out = model_errors(_KnownModel(2, 2, -80.0), agent, batch, torch.Generator().manual_seed(0), seed=1)
    assert set(agent.seeds) == {1}
    assert math.isclose(out["mmse"], (2 * 1.0**2 + 2 * 1.1**2) / 2, rel_tol=1e-5)
    assert math.isclose(out["vme"], 0.5 * ((2 * 2 * 1.0) ** 2 + (2 * 2 * 1.1) ** 2), rel_tol=1e-4)


def test_sample_members_of_a_seed_axis_ensemble_are_that_seeds_members():
    from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble

    torch.manual_seed(0)
    model = ProbabilisticEnsemble(3, 2, DynamicsConfig(members=3, elites=2, hidden=[8], precision="fp32"), seeds=2)
    with torch.no_grad():
        model.max_logvar.fill_(-30.0)  # variance ~ 0: the samples are the means
        model.min_logvar.fill_(-40.0)
    obs, act = torch.randn(5, 3), torch.randn(5, 2)
    for s in range(2):
        pred = sample_members(model, obs, act, torch.Generator().manual_seed(0), seed=s)
        assert pred.shape == (3, 5, 3)
        torch.testing.assert_close(pred, obs + model(obs, act, seed=s)[0][..., 1:], atol=1e-5, rtol=0)
    other = sample_members(model, obs, act, torch.Generator().manual_seed(0), seed=0)
    assert not torch.allclose(pred, other)  # the seeds' members differ
