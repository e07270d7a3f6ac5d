"""Preallocated tensor replay buffers of transitions (D_env and D_model).

A buffer is a ring of ``capacity`` transitions stored as one tensor per field. Memory is
allocated once with :func:`torch.empty`, so on Linux pages are committed only as the
buffer fills. The model buffer's *logical* capacity follows the rollout length (official
MBPO resizes it when k grows, keeping the newest data): :meth:`ReplayBuffer.set_capacity`
does that without reallocating.
"""

from __future__ import annotations

import torch

__all__ = ["FIELDS", "ReplayBuffer"]

FIELDS = ("obs", "act", "rew", "next_obs", "done")


class ReplayBuffer:
    """Ring buffer of ``(obs, act, rew, next_obs, done)`` transitions.

    Args:
        obs_dim: observation width.
        act_dim: action width.
        capacity: physical capacity (the largest logical capacity ever used).
        device: where the tensors live (the training device).

    Shapes: ``obs``/``next_obs`` ``[N, obs_dim]``, ``act`` ``[N, act_dim]``, ``rew`` and
    ``done`` ``[N]`` (float32; ``done`` is 1.0 for a true termination, not a time limit).
    """

    def __init__(self, obs_dim: int, act_dim: int, capacity: int, device: torch.device | str = "cpu"):
        if capacity <= 0:
            raise ValueError(f"capacity must be positive, got {capacity}")
        self.device = torch.device(device)
        self.max_capacity = capacity
        self.capacity = capacity
        widths = {"obs": obs_dim, "act": act_dim, "rew": 0, "next_obs": obs_dim, "done": 0}
        self.data = {
            k: torch.empty((capacity, w) if w else (capacity,), dtype=torch.float32, device=self.device)
            for k, w in widths.items()
        }
        self.ptr = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs, act, rew, next_obs, done) -> None:
        """Add one transition (array-likes for obs/act, floats for rew/done)."""
        i = self.ptr
        for k, v in zip(FIELDS, (obs, act, rew, next_obs, done), strict=True):
            self.data[k][i] = torch.as_tensor(v, dtype=torch.float32)
        self.ptr = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def add_batch(self, batch: dict[str, torch.Tensor]) -> None:
        """Add ``N`` transitions at once (wrapping around the ring; keeps the newest)."""
        n = batch["obs"].shape[0]
        if n == 0:
            return
        if n > self.capacity:
            batch = {k: v[-self.capacity :] for k, v in batch.items()}
            n = self.capacity
        idx = (self.ptr + torch.arange(n, device=self.device)) % self.capacity
        for k in FIELDS:
            value = batch[k].to(self.device, torch.float32).reshape(n, *self.data[k].shape[1:])
            self.data[k].index_copy_(0, idx, value)
        self.ptr = (self.ptr + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def set_capacity(self, capacity: int) -> None:
        """Change the logical capacity, keeping the newest ``min(size, capacity)`` transitions."""
        capacity = min(capacity, self.max_capacity)
        if capacity == self.capacity:
            return
        keep = min(self.size, capacity)
        idx = self._newest(keep)
        for k in FIELDS:
            self.data[k][:keep] = self.data[k][idx]
        self.capacity, self.size, self.ptr = capacity, keep, keep % capacity

    def _newest(self, n: int) -> torch.Tensor:
        """Indices of the newest ``n`` transitions, oldest first."""
        return (self.ptr - n + torch.arange(n, device=self.device)) % self.capacity

    def sample_idx(self, n: int, generator: torch.Generator | None = None) -> torch.Tensor:
        """``n`` uniform indices (with replacement) into the filled part."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty buffer")
        gen_dev = generator.device if generator is not None else self.device
        return torch.randint(self.size, (n,), generator=generator, device=gen_dev).to(self.device)

    def get(self, idx: torch.Tensor) -> dict[str, torch.Tensor]:
        """The transitions at ``idx``, one tensor per field."""
        return {k: v[idx] for k, v in self.data.items()}

    def sample(self, n: int, generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
        """``n`` transitions drawn uniformly with replacement."""
        return self.get(self.sample_idx(n, generator))

    def all(self) -> dict[str, torch.Tensor]:
        """Views of every stored transition (storage order, not time order)."""
        return {k: v[: self.size] for k, v in self.data.items()}

    def recent(self, n: int) -> dict[str, torch.Tensor]:
        """The newest ``n`` transitions (or fewer), oldest first."""
        return self.get(self._newest(min(n, self.size)))

    def state_dict(self) -> dict:
        """The filled part in storage order plus counters (compact: no empty tail).

        Storage order, not time order, so a resumed run samples the same transitions for
        the same indices as one never interrupted.
        """
        fields = {k: v[: self.size].clone() for k, v in self.data.items()}
        return {"fields": fields, "capacity": self.capacity, "size": self.size, "ptr": self.ptr}

    def load_state_dict(self, state: dict) -> None:
        self.capacity = min(int(state["capacity"]), self.max_capacity)
        n = int(state["size"])
        for k in FIELDS:
            self.data[k][:n] = state["fields"][k].to(self.device)
        self.size, self.ptr = n, int(state["ptr"])
