import pytest
import torch

from primacy.data.replay import ReplayBuffer
from primacy.mbpo.rollout import RolloutConfig, branched_rollout, model_buffer_capacity, rollout_length


def test_rollout_length_schedule_hopper():
    cfg = RolloutConfig(min_epoch=20, max_epoch=100, min_length=1, max_length=15, epoch_length=1000)
    assert rollout_length(0, cfg) == 1
    assert rollout_length(20_999, cfg) == 1
    assert rollout_length(60_000, cfg) == 8  # 1 + 0.5 * 14 = 8
    assert rollout_length(100_000, cfg) == 15
    assert rollout_length(500_000, cfg) == 15


def test_constant_rollout_length():
    cfg = RolloutConfig(min_length=1, max_length=1)
    assert {rollout_length(s, cfg) for s in range(0, 300_000, 997)} == {1}


def test_model_buffer_capacity_official_formula():
    cfg = RolloutConfig(batch=100_000, retain_epochs=1, epoch_length=1000)
    assert model_buffer_capacity(15, cfg, 250) == 15 * 100_000 * 4
    assert model_buffer_capacity(15, cfg, 25) == 15 * 100_000 * 40


class _ShiftModel:
    """Seed s's ensemble: next_obs = obs + 1 + s, reward = obs[:, 0]."""

    def step(self, obs, act, generator=None, seed=0):
        return obs + 1 + seed, obs[:, 0].clone()


@pytest.mark.parametrize("seed", [0, 1])
def test_branched_rollout_drops_terminated_branches(seed):
    env_buf = ReplayBuffer(2, 1, 100)
    start = torch.arange(10, dtype=torch.float32)[:, None].repeat(1, 2)
    env_buf.add_batch({"obs": start, "act": torch.zeros(10, 1), "rew": torch.zeros(10), "next_obs": start,
                       "done": torch.zeros(10)})
    model_buf = ReplayBuffer(2, 1, 10_000)

    def term(obs, act, next_obs):  # ends when the first coordinate passes 12
        return next_obs[:, 0] > 12

    out = branched_rollout(_ShiftModel(), lambda o: torch.zeros(o.shape[0], 1), env_buf, model_buf, batch=200,
                           length=5, termination_fn=term, generator=torch.Generator().manual_seed(0), seed=seed)
    data = model_buf.all()
    # every stored transition is one step of the seed's model, and no step continues from a terminal state
    assert torch.equal(data["next_obs"], data["obs"] + 1 + seed)
    assert torch.equal(data["done"], (data["next_obs"][:, 0] > 12).float())
    assert (data["obs"][:, 0] <= 12).all()
    assert out["transitions"] == len(model_buf)
    assert 1.0 <= out["mean_length"] <= 5.0
