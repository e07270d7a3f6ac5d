import torch

from primacy.data.replay import ReplayBuffer


def _batch(start: int, n: int) -> dict[str, torch.Tensor]:
    v = torch.arange(start, start + n, dtype=torch.float32)
    return {"obs": v[:, None].repeat(1, 3), "act": v[:, None], "rew": v, "next_obs": v[:, None].repeat(1, 3) + 1,
            "done": torch.zeros(n)}


def test_ring_keeps_newest_and_counts():
    buf = ReplayBuffer(3, 1, capacity=5)
    buf.add_batch(_batch(0, 4))
    buf.add_batch(_batch(4, 3))
    assert len(buf) == 5
    assert sorted(buf.all()["rew"].tolist()) == [2, 3, 4, 5, 6]
    assert buf.recent(3)["rew"].tolist() == [4, 5, 6]


def test_single_add_matches_batch_add():
    a, b = ReplayBuffer(3, 1, 8), ReplayBuffer(3, 1, 8)
    batch = _batch(0, 6)
    a.add_batch(batch)
    for i in range(6):
        b.add(*(batch[k][i] for k in ("obs", "act", "rew", "next_obs", "done")))
    for k in batch:
        assert torch.equal(a.all()[k], b.all()[k])


def test_set_capacity_keeps_newest_in_order():
    buf = ReplayBuffer(3, 1, capacity=10)
    buf.set_capacity(4)
    buf.add_batch(_batch(0, 6))  # wraps: holds 2..5
    buf.set_capacity(10)
    assert buf.recent(10)["rew"].tolist() == [2, 3, 4, 5]
    buf.add_batch(_batch(6, 2))
    assert buf.recent(10)["rew"].tolist() == [2, 3, 4, 5, 6, 7]
    buf.set_capacity(3)
    assert buf.recent(10)["rew"].tolist() == [5, 6, 7]


def test_sampling_is_reproducible_and_in_range():
    buf = ReplayBuffer(3, 1, capacity=100)
    buf.add_batch(_batch(0, 30))
    s1 = buf.sample(64, torch.Generator().manual_seed(3))["rew"]
    s2 = buf.sample(64, torch.Generator().manual_seed(3))["rew"]
    assert torch.equal(s1, s2)
    assert s1.min() >= 0 and s1.max() < 30


def test_state_dict_round_trip_preserves_layout():
    buf = ReplayBuffer(3, 1, capacity=5)
    buf.add_batch(_batch(0, 7))
    other = ReplayBuffer(3, 1, capacity=5)
    other.load_state_dict(buf.state_dict())
    g1, g2 = torch.Generator().manual_seed(1), torch.Generator().manual_seed(1)
    assert torch.equal(buf.sample(20, g1)["rew"], other.sample(20, g2)["rew"])
    buf.add_batch(_batch(7, 2))
    other.add_batch(_batch(7, 2))
    assert torch.equal(buf.all()["rew"], other.all()["rew"])
