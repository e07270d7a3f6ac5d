"""Tensor ring buffers of transitions (D_env and D_model), stored in chunks as they fill.

A buffer holds up to ``capacity`` transitions, one tensor per field per *chunk* of
``chunk_rows`` rows. A chunk is allocated the first time a write reaches it, so memory
grows with the data, on CUDA as well (where :func:`torch.empty` commits at once), and an
unused tail of the physical capacity is never allocated. No operation copies the whole
buffer: growing or shrinking the logical capacity (official MBPO resizes D_model when the
rollout length k changes, keeping the newest data) reorders rows in place in slices, and
a checkpoint refers to the full chunks instead of cloning them.

The layout is the one of a plain ring buffer over rows ``0 .. capacity-1``: the same
transitions sit at the same indices whatever the chunk size, so sampling is independent
of it (a 1-row chunk and one chunk of the whole capacity give identical runs).
"""

from __future__ import annotations

import torch

__all__ = ["CHUNK_BYTES", "FIELDS", "ReplayBuffer"]

FIELDS = ("obs", "act", "rew", "next_obs", "done")
CHUNK_BYTES = 512 * 2**20
"""Default chunk size: the most a buffer allocates beyond what it holds (and one move's scratch space)."""


class ReplayBuffer:
    """Ring buffer of ``(obs, act, rew, next_obs, done)`` transitions.

    Args:
        obs_dim: observation width.
        act_dim: action width.
        capacity: physical capacity (the largest logical capacity ever used).
        device: where the tensors live (the training device).
        chunk_rows: rows per chunk; default :data:`CHUNK_BYTES` worth of transitions.
        grow_on_load: a loaded state of a smaller capacity that has not wrapped takes this one (D_env: a run
            resumed with a larger ``total_steps`` keeps every transition, as a run started with it does);
            without it a loaded state keeps its own capacity (D_model, resized by its owner).

    Shapes: ``obs``/``next_obs`` ``[N, obs_dim]``, ``act`` ``[N, act_dim]``, ``rew`` and
    ``done`` ``[N]`` (float32; ``done`` is 1.0 for a true termination, not a time limit).
    """

    def __init__(self, obs_dim: int, act_dim: int, capacity: int, device: torch.device | str = "cpu",
                 chunk_rows: int | None = None, grow_on_load: bool = False):
        if capacity <= 0:
            raise ValueError(f"capacity must be positive, got {capacity}")
        self.device = torch.device(device)
        self.max_capacity = capacity
        self.capacity = capacity
        self.grow_on_load = grow_on_load
        self.widths = {"obs": obs_dim, "act": act_dim, "rew": 0, "next_obs": obs_dim, "done": 0}
        row_bytes = 4 * (2 * obs_dim + act_dim + 2)
        self.chunk_rows = int(chunk_rows or max(1, CHUNK_BYTES // row_bytes))
        if self.chunk_rows <= 0:
            raise ValueError(f"chunk_rows must be positive, got {chunk_rows}")
        self._chunks: list[dict[str, torch.Tensor]] = []
        self.ptr = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    @property
    def chunks(self) -> tuple[dict[str, torch.Tensor], ...]:
        """The allocated chunks (field → tensor of ``chunk_rows`` rows, the last one may be shorter)."""
        return tuple(self._chunks)

    @property
    def allocated(self) -> int:
        """Rows allocated so far (at most one chunk more than ever held)."""
        return sum(c["rew"].shape[0] for c in self._chunks)

    # ------------------------------------------------------------------ storage
    def _reserve(self, rows: int) -> None:
        """Allocate chunks until rows ``0 .. rows-1`` exist."""
        while self.allocated < rows:
            start = len(self._chunks) * self.chunk_rows
            n = min(self.chunk_rows, self.max_capacity - start)
            self._chunks.append({k: torch.empty((n, w) if w else (n,), dtype=torch.float32, device=self.device)
                                 for k, w in self.widths.items()})

    def _release(self, rows: int) -> None:
        """Free the chunks that lie wholly at or beyond row ``rows``."""
        del self._chunks[-(-rows // self.chunk_rows):]

    def _pieces(self, lo: int, hi: int):
        """``(chunk, start, stop, offset)`` for the rows ``lo .. hi-1``; offset counts from ``lo``."""
        c = self.chunk_rows
        while lo < hi:
            i, a = divmod(lo, c)
            b = min(c, a + hi - lo)
            yield self._chunks[i], a, b, lo
            lo += b - a

    def _read(self, lo: int, hi: int, copy: bool = False) -> dict[str, torch.Tensor]:
        """Rows ``lo .. hi-1``: views when they lie in one chunk (unless ``copy``), else a copy."""
        parts = [(ch, a, b) for ch, a, b, _ in self._pieces(lo, hi)]
        if len(parts) == 1:
            ch, a, b = parts[0]
            return {k: ch[k][a:b].clone() if copy else ch[k][a:b] for k in FIELDS}
        return {k: torch.cat([ch[k][a:b] for ch, a, b in parts]) for k in FIELDS}

    def _write(self, lo: int, values: dict[str, torch.Tensor]) -> None:
        """Write ``values`` (``n`` rows per field) to rows ``lo .. lo+n-1``."""
        n = values["rew"].shape[0]
        self._reserve(lo + n)
        for ch, a, b, at in self._pieces(lo, lo + n):
            for k in FIELDS:
                ch[k][a:b].copy_(values[k][at - lo : at - lo + b - a])

    def _slice(self) -> int:
        """Rows moved per step when reordering in place (bounds the scratch memory)."""
        return max(1, self.chunk_rows // 4)

    def _reverse(self, lo: int, hi: int) -> None:
        """Reverse rows ``lo .. hi-1`` in place, a slice from each end at a time."""
        step = self._slice()
        while hi - lo > 1:
            s = min(step, (hi - lo) // 2)
            head = {k: v.flip(0) for k, v in self._read(lo, lo + s).items()}  # flip copies
            tail = {k: v.flip(0) for k, v in self._read(hi - s, hi).items()}
            self._write(lo, tail)
            self._write(hi - s, head)
            lo, hi = lo + s, hi - s

    def _to_time_order(self) -> None:
        """Rotate the rows so that ``0 .. size-1`` hold the transitions oldest first."""
        p = self.ptr if self.size == self.capacity else 0
        if p:
            self._reverse(0, p)
            self._reverse(p, self.size)
            self._reverse(0, self.size)
        self.ptr = self.size % self.capacity

    # ------------------------------------------------------------------ writing
    def add(self, obs, act, rew, next_obs, done) -> None:
        """Add one transition (array-likes for obs/act, floats for rew/done)."""
        i = self.ptr
        self._reserve(i + 1)
        chunk, row = self._chunks[i // self.chunk_rows], i % self.chunk_rows
        for k, v in zip(FIELDS, (obs, act, rew, next_obs, done), strict=True):
            chunk[k][row] = torch.as_tensor(v, dtype=torch.float32)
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
        values = {k: batch[k].to(self.device, torch.float32).reshape(n, *((w,) if w else ()))
                  for k, w in self.widths.items()}
        first = min(n, self.capacity - self.ptr)
        self._write(self.ptr, {k: v[:first] for k, v in values.items()})
        if first < n:
            self._write(0, {k: v[first:] for k, v in values.items()})
        self.ptr = (self.ptr + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def set_capacity(self, capacity: int) -> None:
        """Change the logical capacity, keeping the newest ``min(size, capacity)`` transitions
        in rows ``0 ..`` oldest first; rows are moved in place, a slice at a time."""
        capacity = min(capacity, self.max_capacity)
        if capacity == self.capacity:
            return
        keep = min(self.size, capacity)
        self._to_time_order()
        if keep < self.size:  # shrinking a fuller buffer: move the newest rows to the front
            src, step = self.size - keep, self._slice()
            for j in range(0, keep, step):
                self._write(j, self._read(src + j, src + min(j + step, keep), copy=True))
        self.capacity, self.size, self.ptr = capacity, keep, keep % capacity
        self._release(capacity)

    # ------------------------------------------------------------------ reading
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
        """The transitions at ``idx``, one tensor per field (one gather per chunk touched)."""
        if len(self._chunks) == 1:
            return {k: v[idx] for k, v in self._chunks[0].items()}
        chunk_of = torch.div(idx, self.chunk_rows, rounding_mode="floor")
        order = torch.argsort(chunk_of, stable=True)
        counts = torch.bincount(chunk_of, minlength=len(self._chunks)).tolist()
        rows = (idx - chunk_of * self.chunk_rows)[order].split(counts)
        out = {}
        for k, w in self.widths.items():
            gathered = torch.cat([ch[k][r] for ch, r in zip(self._chunks, rows, strict=True) if r.numel()])
            out[k] = torch.empty((idx.shape[0], w) if w else idx.shape, dtype=torch.float32, device=self.device)
            out[k][order] = gathered
        return out

    def sample(self, n: int, generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
        """``n`` transitions drawn uniformly with replacement."""
        return self.get(self.sample_idx(n, generator))

    def all(self) -> dict[str, torch.Tensor]:
        """Every stored transition in storage order, not time order (views within one chunk)."""
        if self.size == 0:
            return {k: torch.empty((0, w) if w else (0,), device=self.device) for k, w in self.widths.items()}
        return self._read(0, self.size)

    def recent(self, n: int) -> dict[str, torch.Tensor]:
        """The newest ``n`` transitions (or fewer), oldest first."""
        return self.get(self._newest(min(n, self.size)))

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict:
        """The filled rows in storage order, one entry per chunk, plus counters.

        Full chunks are referenced, not cloned (``torch.save`` writes them as they are); only
        a partly filled last chunk is copied, so a checkpoint of a 6 GB D_model costs at most
        one chunk of extra memory. Storage order, not time order, so a resumed run samples
        the same transitions for the same indices as one never interrupted.
        """
        pieces = []
        for ch, a, b, _ in self._pieces(0, self.size):
            full = b - a == ch["rew"].shape[0]
            pieces.append({k: ch[k] if full else ch[k][a:b].clone() for k in FIELDS})
        return {"pieces": pieces, "capacity": self.capacity, "size": self.size, "ptr": self.ptr}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`; also reads the one-tensor-per-field layout of older checkpoints.
        Pieces are taken out of ``state`` as they are copied, so the loaded copy is freed as it goes."""
        self.capacity = min(int(state["capacity"]), self.max_capacity)
        self._chunks.clear()
        pieces = state.pop("pieces") if "pieces" in state else [state.pop("fields")]
        at = 0
        while pieces:
            piece = {k: v.to(self.device) for k, v in pieces.pop(0).items()}
            self._write(at, piece)
            at += piece["rew"].shape[0]
        self.size, self.ptr = int(state["size"]), int(state["ptr"])
        if at != self.size:
            raise ValueError(f"buffer state holds {at} rows but says size {self.size}")
        if self.grow_on_load and self.capacity < self.max_capacity and self.ptr == self.size % self.capacity:
            self.capacity, self.ptr = self.max_capacity, self.size  # not wrapped: rows 0 .. size-1 in order
