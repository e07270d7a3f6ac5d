"""Sequence replay for DreamerV2: a stream of steps kept in fixed-size chunks on disk.

Each step is one record ``{obs, action, reward, is_first, is_terminal}``: the observation,
the action that led to it (zeros at an episode's first step), the reward received on the
way, and the episode flags. Records go into an *open chunk* in memory; a full chunk is
written to the run directory (one ``.npy`` per field, atomically) and read back
memory-mapped, so a replay of 1M 64×64 RGB frames (~12 GB) lives in files and the page
cache rather than in the process, and nothing is allocated up front.

A checkpoint holds only the open chunk and the chunk counters: finished chunks are
referred to by index. Chunks written after the checkpoint are deleted when resuming (the
resumed run writes them again, bit for bit); chunks dropped for capacity are deleted only
after a checkpoint that no longer refers to them (:meth:`SequenceReplay.prune`).

Sequences of ``length`` consecutive steps are drawn uniformly over the stream and may
cross episode boundaries; ``is_first`` tells the RSSM where to start a new state (as
DreamerV3's replay does; DreamerV2 samples within episodes).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from primacy.fields import at_least, positive, setting
from primacy.run.checkpoint import atomic_write

__all__ = ["SequenceReplay", "SequenceReplayConfig", "step_spec"]

Spec = Mapping[str, tuple[tuple[int, ...], np.dtype]]


def step_spec(obs_shape: tuple[int, ...], obs_dtype: np.dtype, act_dim: int) -> dict[str, tuple[tuple[int, ...],
                                                                                                   np.dtype]]:
    """The fields of one step record: observation, action, reward and the two episode flags."""
    return {"obs": (tuple(obs_shape), np.dtype(obs_dtype)), "action": ((act_dim,), np.dtype(np.float32)),
            "reward": ((), np.dtype(np.float32)), "is_first": ((), np.dtype(np.float32)),
            "is_terminal": ((), np.dtype(np.float32))}


@dataclass(frozen=True)
class SequenceReplayConfig:
    """Sequence replay (``replay.*``)."""

    capacity: int = setting(2_000_000, "agent steps kept (DreamerV2: 2e6); older chunks are dropped")
    chunk: int = setting(1024, "steps per on-disk chunk (the open chunk is what a checkpoint holds)")
    min_chunks: int = setting(0, "keep at least this many finished chunks whatever the capacity")

    def __post_init__(self) -> None:
        positive("replay.capacity", self.capacity)
        positive("replay.chunk", self.chunk)
        at_least("replay.min_chunks", self.min_chunks, 0)


class SequenceReplay:
    """Chunked step stream with uniform sequence sampling.

    Args:
        folder: where finished chunks are written (inside the run directory).
        spec: field → (shape, dtype) of one step (see :func:`step_spec`).
        cfg: capacity and chunk size.
    """

    def __init__(self, folder: str | Path, spec: Spec, cfg: SequenceReplayConfig):
        self.folder, self.spec, self.cfg = Path(folder), dict(spec), cfg
        self.chunk = cfg.chunk
        self.first = 0  # index of the oldest chunk still sampled
        self.done = 0  # chunks finished (written) so far
        self.fill = 0  # steps in the open chunk
        self._open = {k: np.zeros((self.chunk, *shape), dtype) for k, (shape, dtype) in self.spec.items()}
        self._finished: dict[int, dict[str, np.ndarray]] = {}

    # ------------------------------------------------------------------ counting
    def __len__(self) -> int:
        """Steps that can be sampled (retained chunks plus the open one)."""
        return (self.done - self.first) * self.chunk + self.fill

    @property
    def total(self) -> int:
        """Steps ever added."""
        return self.done * self.chunk + self.fill

    def _path(self, index: int, field: str) -> Path:
        return self.folder / f"{index:07d}.{field}.npy"

    # ------------------------------------------------------------------ writing
    def add(self, step: Mapping[str, np.ndarray | float]) -> None:
        """Append one step record (every field of the spec)."""
        for k in self.spec:
            self._open[k][self.fill] = step[k]
        self.fill += 1
        if self.fill == self.chunk:
            self._finish()

    def _finish(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        for k, arr in self._open.items():
            atomic_write(self._path(self.done, k), lambda f, a=arr: np.save(f, a))
        self._finished[self.done] = self._map(self.done)
        self.done += 1
        self.fill = 0
        keep = max(-(-self.cfg.capacity // self.chunk), self.cfg.min_chunks, 1)
        while self.done - self.first > keep:
            self._finished.pop(self.first, None)
            self.first += 1

    def _map(self, index: int) -> dict[str, np.ndarray]:
        return {k: np.load(self._path(index, k), mmap_mode="r") for k in self.spec}

    def prune(self) -> None:
        """Delete chunk files older than ``first`` (call after a checkpoint no longer refers to them)."""
        if not self.folder.is_dir():
            return
        for path in self.folder.glob("*.npy"):
            if int(path.name.split(".")[0]) < self.first:
                path.unlink(missing_ok=True)

    # ------------------------------------------------------------------ reading
    def _rows(self, start: int, n: int) -> dict[str, np.ndarray]:
        """``n`` consecutive steps from stream position ``start`` (a copy)."""
        parts: dict[str, list[np.ndarray]] = {k: [] for k in self.spec}
        while n > 0:
            index, offset = divmod(start, self.chunk)
            src = self._open if index == self.done else self._finished[index]
            take = min(n, self.chunk - offset)
            for k in self.spec:
                parts[k].append(src[k][offset : offset + take])
            start, n = start + take, n - take
        return {k: np.concatenate(v) if len(v) > 1 else np.array(v[0]) for k, v in parts.items()}

    def sample(self, batch: int, length: int, generator: torch.Generator) -> dict[str, np.ndarray]:
        """``batch`` sequences of ``length`` consecutive steps, drawn uniformly: field → ``[batch, length, ...]``."""
        lo, hi = self.first * self.chunk, self.total - length
        if hi < lo:
            raise ValueError(f"replay holds {len(self)} steps, fewer than one sequence of {length}")
        starts = torch.randint(lo, hi + 1, (batch,), generator=generator, device=generator.device).tolist()
        seqs = [self._rows(s, length) for s in starts]
        return {k: np.stack([s[k] for s in seqs]) for k in self.spec}

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict:
        """Counters and the open chunk's filled rows; finished chunks stay in their files."""
        return {"first": self.first, "done": self.done, "fill": self.fill, "chunk": self.chunk,
                "open": {k: v[: self.fill].copy() for k, v in self._open.items()}}

    def load_state_dict(self, state: dict) -> None:
        """Restore counters and the open chunk; map the retained chunks from disk, delete later ones.

        Raises:
            ValueError: the chunk size differs, or a chunk file the checkpoint refers to is missing.
        """
        if int(state["chunk"]) != self.chunk:
            raise ValueError(f"the replay was written in chunks of {state['chunk']} steps, not {self.chunk}")
        self.first, self.done, self.fill = int(state["first"]), int(state["done"]), int(state["fill"])
        for k, v in state["open"].items():
            self._open[k][: self.fill] = v
        if self.folder.is_dir():
            for path in self.folder.iterdir():
                stem = path.name.split(".")[0]
                if path.name.endswith(".tmp") or (stem.isdigit() and int(stem) >= self.done):
                    path.unlink(missing_ok=True)  # half-written, or written after the checkpoint
        missing = [str(self._path(i, k)) for i in range(self.first, self.done) for k in self.spec
                   if not self._path(i, k).is_file()]
        if missing:
            raise ValueError(f"replay chunk files are missing ({len(missing)}, e.g. {missing[0]})")
        self._finished = {i: self._map(i) for i in range(self.first, self.done)}

