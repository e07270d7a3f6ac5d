"""replay.npz and policy.pt: what one run leaves for others, and the errors for bad ones."""

import json

import numpy as np
import pytest
import torch

from primacy.agents.policy_file import load_policy, policy_meta, save_policy
from primacy.agents.sac import SAC, SACConfig
from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import load_replay, replay_meta, save_replay
from primacy.errors import ArtifactError


def _buffer(n: int, capacity: int) -> ReplayBuffer:
    buf = ReplayBuffer(3, 2, capacity)
    for i in range(n):
        buf.add(np.full(3, i), np.full(2, -i), float(i), np.full(3, i + 1), float(i % 2))
    return buf


def test_replay_round_trip_is_oldest_first_float32(tmp_path):
    buf = _buffer(7, capacity=5)  # wrapped ring: keeps transitions 2..6
    save_replay(tmp_path / "replay.npz", buf, "Hopper-v5", env_step=7)
    data, meta = load_replay(tmp_path, env="Hopper-v5", dims=(3, 2))  # a run dir works too
    assert meta["size"] == 5 and meta["env_step"] == 7 and meta["env"] == "Hopper-v5"
    assert data["rew"].tolist() == [2.0, 3.0, 4.0, 5.0, 6.0]
    assert data["obs"][:, 0].tolist() == [2.0, 3.0, 4.0, 5.0, 6.0]
    assert data["next_obs"][:, 0].tolist() == [3.0, 4.0, 5.0, 6.0, 7.0]
    assert data["act"][:, 1].tolist() == [-2.0, -3.0, -4.0, -5.0, -6.0]
    assert data["done"].tolist() == [0.0, 1.0, 0.0, 1.0, 0.0]
    assert all(v.dtype == torch.float32 for v in data.values())
    with np.load(tmp_path / "replay.npz") as z:  # readable without primacy
        assert z["obs"].dtype == np.float32 and json.loads(str(z["meta"]))["size"] == 5


@pytest.mark.parametrize(
    ("env", "dims", "message"),
    [("Walker2d-v5", (3, 2), "is from Hopper-v5, but this run is Walker2d-v5"),
     ("Hopper-v5", (11, 3), "has obs/act sizes 3/2, but Hopper-v5 has 11/3")],
)
def test_replay_mismatch_is_one_clear_line(tmp_path, env, dims, message):
    save_replay(tmp_path / "replay.npz", _buffer(4, 4), "Hopper-v5", env_step=4)
    with pytest.raises(ArtifactError, match=message) as exc:
        replay_meta(tmp_path, env=env, dims=dims)
    assert "\n" not in str(exc.value)


def test_missing_or_foreign_files_are_rejected(tmp_path):
    with pytest.raises(ArtifactError, match="no replay.npz there"):
        replay_meta(tmp_path)
    with pytest.raises(ArtifactError, match="no policy.pt there"):
        policy_meta(tmp_path / "nowhere")
    np.savez(tmp_path / "replay.npz", obs=np.zeros(3))
    with pytest.raises(ArtifactError, match="not a primacy replay buffer"):
        replay_meta(tmp_path)
    (tmp_path / "policy.pt").write_text("not a checkpoint")
    with pytest.raises(ArtifactError, match="not a primacy policy"):
        policy_meta(tmp_path)


@pytest.mark.parametrize("seeds", [1, 3])
@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_saved_policy_acts_like_the_agent(tmp_path, precision, seeds):
    torch.manual_seed(0)
    cfg = SACConfig(hidden=[16, 16], act="relu", precision=precision)
    agent = SAC(5, 2, cfg, target_entropy=-2.0, seeds=seeds)
    s = seeds - 1  # the last seed: with several, its slice of the seed axis (what its run dir's policy.pt holds)
    actor = agent.actor if seeds == 1 else agent.actor_state(s)  # a one-member actor, or a seed's state dict
    save_policy(tmp_path / "policy.pt", actor, env="Hopper-v5", obs_dim=5, act_dim=2,
                hidden=cfg.hidden, act=cfg.act, env_step=123, precision=precision)
    policy = load_policy(tmp_path, env="Hopper-v5", dims=(5, 2))
    assert policy.meta["precision"] == precision
    assert policy.meta["env_step"] == 123
    obs = torch.randn(8, 5)
    assert torch.equal(policy.act(obs, deterministic=True), agent.act(obs, deterministic=True, seed=s))
    if seeds > 1:  # not another seed's policy
        assert not torch.equal(policy.act(obs, deterministic=True), agent.act(obs, deterministic=True, seed=0))
    assert policy.act(obs[0]).shape == (2,)
    torch.manual_seed(1)
    sampled = policy.act(obs)
    torch.manual_seed(1)
    assert torch.equal(sampled, agent.act(obs, seed=s))  # same tanh-Gaussian sampling
    with pytest.raises(ArtifactError, match="is from Hopper-v5"):
        load_policy(tmp_path, env="Ant-v5")
