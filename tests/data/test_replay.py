import pytest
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


class PlainRing:
    """Oracle: the one-tensor-per-field ring that preceded chunked storage (same layout rules)."""

    def __init__(self, capacity: int):
        self.max_capacity = self.capacity = capacity
        self.rew = torch.zeros(capacity)
        self.ptr = self.size = 0

    def add_batch(self, rew: torch.Tensor) -> None:
        rew = rew[-self.capacity :]
        idx = (self.ptr + torch.arange(rew.shape[0])) % self.capacity
        self.rew.index_copy_(0, idx, rew)
        self.ptr = (self.ptr + rew.shape[0]) % self.capacity
        self.size = min(self.size + rew.shape[0], self.capacity)

    def set_capacity(self, capacity: int) -> None:
        capacity = min(capacity, self.max_capacity)
        if capacity == self.capacity:
            return
        keep = min(self.size, capacity)
        idx = (self.ptr - keep + torch.arange(keep)) % self.capacity
        self.rew[:keep] = self.rew[idx].clone()
        self.capacity, self.size, self.ptr = capacity, keep, keep % capacity


@pytest.mark.parametrize("chunk_rows", [1, 2, 3, 7, 64, None])
def test_chunked_storage_has_the_plain_ring_layout_through_random_operations(chunk_rows):
    ops = torch.Generator().manual_seed(0)
    buf, ring = ReplayBuffer(3, 1, capacity=40, chunk_rows=chunk_rows), PlainRing(40)
    start = 0
    for _ in range(300):
        if torch.rand((), generator=ops) < 0.2:
            cap = int(torch.randint(1, 45, (), generator=ops))
            buf.set_capacity(cap)
            ring.set_capacity(cap)
        else:
            n = int(torch.randint(0, 50, (), generator=ops))  # up to more than the capacity
            buf.add_batch(_batch(start, n))
            ring.add_batch(torch.arange(start, start + n, dtype=torch.float32))
            start += n
        assert (len(buf), buf.ptr, buf.capacity) == (ring.size, ring.ptr, ring.capacity)
        stored = buf.all()
        assert torch.equal(stored["rew"], ring.rew[: ring.size])  # same rows at the same indices
        assert torch.equal(stored["obs"], stored["rew"][:, None].repeat(1, 3))  # fields stay aligned
        assert torch.equal(stored["next_obs"], stored["obs"] + 1)
        if len(buf):
            idx = buf.sample_idx(25, torch.Generator().manual_seed(start))
            assert torch.equal(buf.get(idx)["rew"], ring.rew[idx])
            assert torch.equal(buf.get(idx)["act"][:, 0], ring.rew[idx])
            assert buf.recent(5)["rew"].tolist() == sorted(ring.rew[: ring.size].tolist())[-5:]


def test_chunks_are_allocated_as_the_buffer_fills_and_freed_when_it_shrinks():
    buf = ReplayBuffer(3, 1, capacity=100, chunk_rows=10)
    assert buf.allocated == 0  # nothing up front
    buf.add_batch(_batch(0, 25))
    assert buf.allocated == 30 and len(buf.chunks) == 3
    for i in range(6):
        buf.add(*(v[0] for v in _batch(25 + i, 1).values()))
    assert buf.allocated == 40
    buf.set_capacity(12)
    assert buf.allocated == 20 and buf.recent(12)["rew"].tolist() == list(range(19, 31))
    buf.set_capacity(100)
    buf.add_batch(_batch(31, 30))
    assert buf.allocated == 50 and len(buf) == 42


def test_state_dict_refers_to_full_chunks_and_loads_into_any_chunk_size():
    buf = ReplayBuffer(3, 1, capacity=50, chunk_rows=4)
    buf.add_batch(_batch(0, 30))
    buf.set_capacity(20)
    buf.add_batch(_batch(30, 7))
    state = buf.state_dict()
    assert state["pieces"][0]["obs"].data_ptr() == buf.chunks[0]["obs"].data_ptr()  # not a clone
    assert sum(p["rew"].shape[0] for p in state["pieces"]) == len(buf)
    for rows in (1, 5, None):
        other = ReplayBuffer(3, 1, capacity=50, chunk_rows=rows)
        other.load_state_dict(buf.state_dict())
        g1, g2 = torch.Generator().manual_seed(4), torch.Generator().manual_seed(4)
        assert torch.equal(buf.sample(40, g1)["rew"], other.sample(40, g2)["rew"])
        other.set_capacity(50)
        other.add_batch(_batch(37, 9))
        assert other.recent(50)["rew"].tolist() == list(range(17, 46))


def test_loads_the_one_tensor_per_field_layout_of_older_checkpoints():
    buf = ReplayBuffer(3, 1, capacity=10, chunk_rows=3)
    old = {"fields": {k: v.clone() for k, v in _batch(0, 8).items()}, "capacity": 10, "size": 8, "ptr": 8}
    buf.load_state_dict(old)
    assert buf.all()["rew"].tolist() == list(range(8)) and buf.ptr == 8
